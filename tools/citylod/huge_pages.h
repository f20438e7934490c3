#pragma once

namespace citylod::cli
{

//! From now on, blocks of 4 MB and more that operator new hands out are advised to the kernel as
//! transparent huge pages (huge_pages.cpp says why). True when the advice is on: the kernel is in
//! madvise mode, the user has not set glibc's own hugetlb tunable, and CITYLOD_HUGE_PAGES is not 0.
bool advise_huge_pages();

}  // namespace citylod::cli

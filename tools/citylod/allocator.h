#pragma once

namespace citylod::cli
{

//! Keeps glibc's allocator from handing large blocks back to the kernel after every building.
//! A run allocates and frees meshes of tens of MB per building; by default each is a fresh mmap,
//! faulted in and zeroed page by page and unmapped when freed, and with several threads in one
//! process those faults and unmaps contend for the address-space lock. On the 5 M-face benchmark
//! city this cost 15-20 % of the CPU time and held the speed-up on 2 threads near 1.5x (see
//! docs/benchmarks.md, "City run"). Peak RSS grows by the reuse slack (about 20 % there). A user's
//! own MALLOC_MMAP_THRESHOLD_ / MALLOC_TRIM_THRESHOLD_ / MALLOC_TOP_PAD_ settings are kept.
void tune_allocator();

}  // namespace citylod::cli

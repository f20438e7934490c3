#pragma once
//! \file whole_process.h
//! The whole-process comparison of issue #5: load + simplify + save of one big file by each tool,
//! as a user would run it, timed from the first byte read to the last byte written.

#include <string>
#include <vector>

namespace citylod::peers
{

//! `--whole MESH --vertices N [--threads N] [--skip-cgal]`: prints one line per tool.
int whole_process_main(const std::vector<std::string>& args);

//! `--make-block PATH --faces N`: writes the noisy synthetic block of about N triangles.
int make_block_main(const std::vector<std::string>& args);

}  // namespace citylod::peers

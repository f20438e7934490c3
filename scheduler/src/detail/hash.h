#pragma once
// SHA-256 (OpenSSL) of config documents, input files and building keys: run ids and the resume
// journal compare these digests, so they must be stable across machines and versions.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

class Sha256
{
public:
    Sha256();
    ~Sha256();
    Sha256(const Sha256&) = delete;
    Sha256& operator=(const Sha256&) = delete;

    void update(std::string_view bytes);
    //! Appends \p field and a separator, so ("ab", "c") and ("a", "bc") differ.
    void field(std::string_view field);
    //! Lower-case hex of the digest; the object cannot be updated afterwards.
    [[nodiscard]] std::string hex();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

[[nodiscard]] std::string sha256_hex(std::string_view bytes);

//! Digest of a file's bytes. \return io_error naming the file.
[[nodiscard]] Result<std::string> sha256_file(const std::filesystem::path& path);

}  // namespace citylod::scheduler::detail

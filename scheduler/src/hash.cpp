#include "detail/hash.h"

#include <array>
#include <fstream>
#include <openssl/evp.h>
#include <stdexcept>
#include <vector>

namespace citylod::scheduler::detail
{

struct Sha256::Impl
{
    EVP_MD_CTX* context = nullptr;
};

Sha256::Sha256() : impl_(std::make_unique<Impl>())
{
    impl_->context = EVP_MD_CTX_new();
    if (impl_->context == nullptr || EVP_DigestInit_ex(impl_->context, EVP_sha256(), nullptr) != 1)
    {
        throw std::runtime_error("OpenSSL: cannot initialise SHA-256");
    }
}

Sha256::~Sha256()
{
    EVP_MD_CTX_free(impl_->context);
}

void Sha256::update(std::string_view bytes)
{
    if (!bytes.empty())
    {
        EVP_DigestUpdate(impl_->context, bytes.data(), bytes.size());
    }
}

void Sha256::field(std::string_view field)
{
    // The length first: no separator byte can be confused with field content.
    const std::string length = std::to_string(field.size()) + ":";
    update(length);
    update(field);
}

std::string Sha256::hex()
{
    std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
    unsigned int size = 0;
    EVP_DigestFinal_ex(impl_->context, digest.data(), &size);
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string text;
    for (unsigned int i = 0; i < size; ++i)
    {
        text += kDigits[digest[i] >> 4U];
        text += kDigits[digest[i] & 15U];
    }
    return text;
}

std::string sha256_hex(std::string_view bytes)
{
    Sha256 hash;
    hash.update(bytes);
    return hash.hex();
}

Result<std::string> sha256_file(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        return Status::error(Errc::io_error, path.string() + ": cannot open for reading");
    }
    Sha256 hash;
    std::vector<char> buffer(std::size_t{1} << 20U);
    while (in)
    {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        hash.update(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
    }
    if (in.bad())
    {
        return Status::error(Errc::io_error, path.string() + ": read error");
    }
    return hash.hex();
}

}  // namespace citylod::scheduler::detail

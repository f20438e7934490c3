#pragma once
//! \file meshopt_encode.h
//! Encoders of the EXT_meshopt_compression bitstreams (glTF extension, Appendix A), written from
//! the specification: mode ATTRIBUTES (vertex codec, version 0) and mode TRIANGLES (index codec,
//! version 1). Filter NONE only. The meshoptimizer library itself is kept out of the product.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! \p data as `data.size() / stride` elements of \p stride bytes in the attribute codec.
//! \pre stride is a multiple of 4 in [4, 256], data.size() a non-zero multiple of stride.
[[nodiscard]] std::vector<unsigned char> meshopt_encode_attributes(
    std::span<const unsigned char> data, std::size_t stride);

//! A triangle list (indices.size() a multiple of 3) in the triangle codec. The codec keeps the
//! triangles and their order but may rotate a triangle's corners (winding kept): \p decoded, when
//! given, receives the indices as the decoder returns them. Encoding that output again decodes to
//! it unchanged, so a writer that stores it uncompressed gets byte-exact compression.
[[nodiscard]] std::vector<unsigned char> meshopt_encode_triangles(
    std::span<const std::uint32_t> indices, std::vector<std::uint32_t>* decoded = nullptr);

//! The GLB \p glb (one binary buffer, as encode_glb writes it) with every buffer view compressed:
//! views of target ELEMENT_ARRAY_BUFFER (triangle lists of 32-bit indices) in mode TRIANGLES,
//! the others in mode ATTRIBUTES with the view's stride (or its accessor's element size). The
//! binary chunk then holds only the compressed streams; the views point at a placeholder buffer
//! marked `fallback` with the uncompressed layout, and the extension is required.
//! \return bad_params naming the view when one does not fit the codecs (a bug of the writer: no
//! file a decoder would refuse is written).
[[nodiscard]] Result<std::string> meshopt_compress_glb(std::string_view glb);

}  // namespace citylod::scheduler::detail

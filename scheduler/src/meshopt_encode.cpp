// EXT_meshopt_compression encoders, from the extension's specification (KhronosGroup/glTF,
// extensions/2.0/Vendor/EXT_meshopt_compression/README.md, "Appendix A: Bitstream"):
//  - mode 0, attributes, version 0 (header 0xa0): per block of elements, per byte position, the
//    zigzag deltas to the previous element, in groups of 16 stored as 0, 2, 4 or 8 bits each;
//  - mode 1, triangles, version 1 (header 0xe1): one code byte per triangle against a FIFO of
//    recent edges and one of recent vertices, extra bytes for indices that fit no code.
// The decoder is the specification; these encoders only have to produce streams it reads back
// exactly. Their choices (group widths, the code table, the order of the tests) follow the
// specification's hints, not the reference encoder's heuristics.
#include "detail/meshopt_encode.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstddef>

namespace citylod::scheduler::detail
{
namespace
{

constexpr std::size_t kGroup = 16;         // elements per delta group
constexpr std::size_t kTailMin = 32;       // the baseline element is padded to this
constexpr std::size_t kBlockBytes = 8192;  // an attribute block's elements fit in this
constexpr std::size_t kBlockMax = 256;

unsigned char zigzag8(unsigned char delta)
{
    const unsigned shifted = static_cast<unsigned>(delta) << 1u;
    return static_cast<unsigned char>((delta & 0x80u) != 0 ? ~shifted : shifted);
}

// Bytes one group of 16 deltas takes at a width (0: all zero, 2 or 4: sentinel coding, 8: raw);
// SIZE_MAX when the width cannot hold the group.
std::size_t group_size(std::span<const unsigned char, kGroup> deltas, unsigned bits)
{
    if (bits == 0)
    {
        return std::all_of(deltas.begin(), deltas.end(), [](unsigned char d) { return d == 0; })
                   ? 0
                   : SIZE_MAX;
    }
    if (bits == 8)
    {
        return kGroup;
    }
    const unsigned sentinel = (1u << bits) - 1u;
    return kGroup * bits / 8 + static_cast<std::size_t>(std::count_if(deltas.begin(), deltas.end(),
                                                                      [sentinel](unsigned char d)
                                                                      { return d >= sentinel; }));
}

void write_group(std::vector<unsigned char>& out, std::span<const unsigned char, kGroup> deltas,
                 unsigned bits)
{
    if (bits == 0)
    {
        return;
    }
    if (bits == 8)
    {
        out.insert(out.end(), deltas.begin(), deltas.end());
        return;
    }
    // First delta in the most significant bits; a delta the width cannot hold is the sentinel
    // (all ones) and follows the packed bits as a whole byte.
    const unsigned sentinel = (1u << bits) - 1u;
    const std::size_t per_byte = 8 / bits;
    for (std::size_t i = 0; i < kGroup; i += per_byte)
    {
        unsigned byte = 0;
        for (std::size_t k = 0; k < per_byte; ++k)
        {
            byte = (byte << bits) | std::min<unsigned>(deltas[i + k], sentinel);
        }
        out.push_back(static_cast<unsigned char>(byte));
    }
    for (const unsigned char d : deltas)
    {
        if (d >= sentinel)
        {
            out.push_back(d);
        }
    }
}

// One data block: 2 header bits per group (group 0 in the low bits), then the groups.
void write_data_block(std::vector<unsigned char>& out, std::span<const unsigned char> deltas)
{
    const std::size_t groups = deltas.size() / kGroup;
    const std::size_t header = out.size();
    out.resize(out.size() + (groups + 3) / 4, 0);
    for (std::size_t g = 0; g < groups; ++g)
    {
        const std::span<const unsigned char, kGroup> group(deltas.data() + g * kGroup, kGroup);
        unsigned best_code = 3;
        std::size_t best = group_size(group, 8);
        for (const unsigned code : {0u, 1u, 2u})
        {
            const std::size_t size = group_size(group, code == 0 ? 0 : 1u << code);
            if (size < best)
            {
                best = size;
                best_code = code;
            }
        }
        out[header + g / 4] =
            static_cast<unsigned char>(out[header + g / 4] | (best_code << ((g % 4) * 2)));
        write_group(out, group, best_code == 0 ? 0 : 1u << best_code);
    }
}

// Triangle codec state, mirrored by the decoder.
struct TriangleCoder
{
    static constexpr std::uint32_t kEmpty = UINT32_MAX;  // never an index of a real mesh

    std::array<std::array<std::uint32_t, 2>, 16> edges{};
    std::array<std::uint32_t, 16> vertices{};
    std::size_t edge_offset = 0;
    std::size_t vertex_offset = 0;
    std::uint32_t next = 0;
    std::uint32_t last = 0;
    std::vector<unsigned char> codes;
    std::vector<unsigned char> data;

    TriangleCoder()
    {
        for (auto& edge : edges)
        {
            edge = {kEmpty, kEmpty};
        }
        vertices.fill(kEmpty);
    }

    void push_edge(std::uint32_t a, std::uint32_t b)
    {
        edges[edge_offset] = {a, b};
        edge_offset = (edge_offset + 1) & 15u;
    }
    void push_vertex(std::uint32_t v)
    {
        vertices[vertex_offset] = v;
        vertex_offset = (vertex_offset + 1) & 15u;
    }
    // Age of \p v in the vertex FIFO (0 = most recent), -1 when absent.
    [[nodiscard]] int vertex_age(std::uint32_t v) const
    {
        for (std::size_t i = 0; i < 16; ++i)
        {
            if (vertices[(vertex_offset - 1 - i) & 15u] == v)
            {
                return static_cast<int>(i);
            }
        }
        return -1;
    }
    // Age of an edge of (a, b, c) in the edge FIFO and the rotation that puts it first
    // (0: ab, 1: bc, 2: ca), or -1.
    [[nodiscard]] int edge_age(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                               int& rotation) const
    {
        for (std::size_t i = 0; i < 16; ++i)
        {
            const auto& edge = edges[(edge_offset - 1 - i) & 15u];
            const std::array<std::array<std::uint32_t, 2>, 3> sides{{{a, b}, {b, c}, {c, a}}};
            for (int r = 0; r < 3; ++r)
            {
                if (edge == sides[static_cast<std::size_t>(r)])
                {
                    rotation = r;
                    return static_cast<int>(i);
                }
            }
        }
        return -1;
    }
    // A free-standing index: zigzag delta to `last` as unsigned LEB128.
    void write_index(std::uint32_t index)
    {
        const std::uint32_t delta = index - last;
        std::uint32_t v =
            (delta << 1u) ^ static_cast<std::uint32_t>(static_cast<std::int32_t>(delta) >> 31);
        do
        {
            data.push_back(static_cast<unsigned char>((v & 127u) | (v > 127u ? 128u : 0u)));
            v >>= 7u;
        } while (v != 0);
        last = index;
    }
};

// Pairs (b, c) of codes 0xf0..0xfd, one nibble each: 0 = `next`, k = the vertex FIFO at age k-1.
// 0x00 (two new vertices) must be in the table: written as an explicit byte it means a restart.
// No nibble may be 0xf and the last two bytes must be 0 (the specification's limits).
constexpr std::array<unsigned char, 16> kCodeAux = {0x00, 0x01, 0x10, 0x02, 0x20, 0x12, 0x21, 0x03,
                                                    0x30, 0x13, 0x31, 0x23, 0x32, 0x04, 0x00, 0x00};

}  // namespace

std::vector<unsigned char> meshopt_encode_attributes(std::span<const unsigned char> data,
                                                     std::size_t stride)
{
    assert(stride % 4 == 0 && stride >= 4 && stride <= 256);
    assert(!data.empty() && data.size() % stride == 0);
    const std::size_t count = data.size() / stride;
    std::vector<unsigned char> out{0xa0};
    // Each element is delta-coded against the previous one, the first against itself (the
    // baseline in the tail).
    std::vector<unsigned char> previous(data.begin(),
                                        data.begin() + static_cast<std::ptrdiff_t>(stride));
    const std::size_t block = std::min((kBlockBytes / stride) & ~(kGroup - 1), kBlockMax);
    std::vector<unsigned char> deltas;
    for (std::size_t start = 0; start < count; start += block)
    {
        const std::size_t n = std::min(block, count - start);
        for (std::size_t k = 0; k < stride; ++k)
        {
            // Padding deltas of the last group are zero; the decoder drops them.
            deltas.assign((n + kGroup - 1) & ~(kGroup - 1), 0);
            unsigned char p = previous[k];
            for (std::size_t i = 0; i < n; ++i)
            {
                const unsigned char v = data[(start + i) * stride + k];
                deltas[i] = zigzag8(static_cast<unsigned char>(v - p));
                p = v;
            }
            write_data_block(out, deltas);
        }
        const auto last = data.begin() + static_cast<std::ptrdiff_t>((start + n - 1) * stride);
        previous.assign(last, last + static_cast<std::ptrdiff_t>(stride));
    }
    // Tail: the baseline element, zero-padded in front to 32 bytes, ends the stream (the decoder
    // finds it from the end).
    if (stride < kTailMin)
    {
        out.resize(out.size() + kTailMin - stride, 0);
    }
    out.insert(out.end(), data.begin(), data.begin() + static_cast<std::ptrdiff_t>(stride));
    return out;
}

std::vector<unsigned char> meshopt_encode_triangles(std::span<const std::uint32_t> indices,
                                                    std::vector<std::uint32_t>* decoded)
{
    assert(indices.size() % 3 == 0);
    TriangleCoder coder;
    if (decoded != nullptr)
    {
        decoded->clear();
    }
    const auto emit = [decoded](std::uint32_t a, std::uint32_t b, std::uint32_t c)
    {
        if (decoded != nullptr)
        {
            decoded->insert(decoded->end(), {a, b, c});
        }
    };
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3)
    {
        std::array<std::uint32_t, 3> tri{indices[t], indices[t + 1], indices[t + 2]};
        int rotation = 0;
        const int edge = coder.edge_age(tri[0], tri[1], tri[2], rotation);
        if (edge >= 0 && edge < 15)
        {
            // A known edge (a, b) and a third vertex c.
            std::rotate(tri.begin(), tri.begin() + rotation, tri.end());
            const auto [a, b, c] = tri;
            const int age = coder.vertex_age(c);
            unsigned code = 15;
            if (age >= 1 && age <= 12)
            {
                code = static_cast<unsigned>(age);
            }
            else if (c == coder.next)
            {
                code = 0;
                ++coder.next;
            }
            else if (c + 1 == coder.last)
            {
                code = 13;
                coder.last = c;
            }
            else if (c == coder.last + 1)
            {
                code = 14;
                coder.last = c;
            }
            coder.codes.push_back(
                static_cast<unsigned char>((static_cast<unsigned>(edge) << 4u) | code));
            if (code == 15)
            {
                coder.write_index(c);
            }
            if (code == 0 || code >= 13)
            {
                coder.push_vertex(c);
            }
            coder.push_edge(c, b);
            coder.push_edge(a, c);
            emit(a, b, c);
            continue;
        }
        // No known edge: rotate `next` (a new vertex) first when the triangle has it.
        rotation = tri[1] == coder.next ? 1 : tri[2] == coder.next ? 2 : 0;
        std::rotate(tri.begin(), tri.begin() + rotation, tri.end());
        const auto [a, b, c] = tri;
        const int age_b = coder.vertex_age(b);
        const int age_c = coder.vertex_age(c);
        // Per vertex: 0 = next, 1..14 = FIFO age + 1, 15 = explicit index. Reading b and c from
        // the FIFO happens before any push, as in the decoder.
        unsigned fa = 15;
        if (a == coder.next)
        {
            fa = 0;
            ++coder.next;
        }
        const auto classify = [&](std::uint32_t v, int age)
        {
            if (age >= 0 && age < 14)
            {
                return static_cast<unsigned>(age) + 1;
            }
            if (v == coder.next)
            {
                ++coder.next;
                return 0u;
            }
            return 15u;
        };
        const unsigned fb = classify(b, age_b);
        const unsigned fc = classify(c, age_c);
        const auto aux = static_cast<unsigned char>((fb << 4u) | fc);
        const auto* found = std::find(kCodeAux.begin(), kCodeAux.begin() + 14, aux);
        if (fa == 0 && found != kCodeAux.begin() + 14)
        {
            coder.codes.push_back(static_cast<unsigned char>(
                0xf0u | static_cast<unsigned>(found - kCodeAux.begin())));
        }
        else
        {
            // aux is never 0 here (that would restart `next`): with a == next, (0, 0) is in the
            // table; with a != next, no vertex is `next`, so neither nibble is 0.
            assert(aux != 0);
            coder.codes.push_back(fa == 0 ? 0xfe : 0xff);
            coder.data.push_back(aux);
        }
        if (fa == 15)
        {
            coder.write_index(a);
        }
        if (fb == 15)
        {
            coder.write_index(b);
        }
        if (fc == 15)
        {
            coder.write_index(c);
        }
        coder.push_vertex(a);
        if (fb == 0 || fb == 15)
        {
            coder.push_vertex(b);
        }
        if (fc == 0 || fc == 15)
        {
            coder.push_vertex(c);
        }
        coder.push_edge(b, a);
        coder.push_edge(c, b);
        coder.push_edge(a, c);
        emit(a, b, c);
    }
    std::vector<unsigned char> out{0xe1};
    out.insert(out.end(), coder.codes.begin(), coder.codes.end());
    out.insert(out.end(), coder.data.begin(), coder.data.end());
    // Tail: the code table, which the decoder reads from the end of the stream.
    out.insert(out.end(), kCodeAux.begin(), kCodeAux.end());
    return out;
}

}  // namespace citylod::scheduler::detail

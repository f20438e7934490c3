// The layout is write_mesh's, written with the same record functions (citylod/core/io_layout.h):
// OBJ "v x y z" lines with 17 significant digits then 1-based "f a b c" lines; PLY with double x,
// y, z and a uchar/int index list, binary little endian or ASCII. Keeping it lets every mesh reader
// open the streamed files, and read_written_mesh read them back.

#include "detail/mesh_stream.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "citylod/core/io_layout.h"

namespace citylod::scheduler::detail
{
namespace
{

Status parse_error(const std::filesystem::path& path, const std::string& what)
{
    return Status::error(Errc::parse_error,
                         path.string() + ": " + what + " (not a mesh file as citylod writes it)");
}

template <class T>
T from_le(const char* bytes)
{
    std::array<char, sizeof(T)> raw;
    std::memcpy(raw.data(), bytes, sizeof(T));
    if constexpr (std::endian::native == std::endian::big)
    {
        std::reverse(raw.begin(), raw.end());
    }
    return std::bit_cast<T>(raw);
}

// Whitespace-separated tokens of one line.
class Tokens
{
public:
    explicit Tokens(std::string_view line) : rest_(line) {}
    std::string_view next()
    {
        const auto start = rest_.find_first_not_of(" \t\r");
        if (start == std::string_view::npos)
        {
            rest_ = {};
            return {};
        }
        rest_.remove_prefix(start);
        const auto end = std::min(rest_.find_first_of(" \t\r"), rest_.size());
        const std::string_view token = rest_.substr(0, end);
        rest_.remove_prefix(end);
        return token;
    }
    template <class T>
    bool number(T& value)
    {
        const std::string_view token = next();
        const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
        return !token.empty() && error == std::errc() && end == token.data() + token.size();
    }

private:
    std::string_view rest_;
};

// Calls \p each for every line of \p text from \p offset; stops at the first false.
template <class Each>
bool for_lines(std::string_view text, std::size_t offset, Each each)
{
    while (offset < text.size())
    {
        const std::size_t end = std::min(text.find('\n', offset), text.size());
        if (!each(text.substr(offset, end - offset)))
        {
            return false;
        }
        offset = end + 1;
    }
    return true;
}

bool valid_triangle(const std::array<std::int64_t, 3>& corners, std::size_t vertices)
{
    return std::all_of(corners.begin(), corners.end(),
                       [vertices](std::int64_t c)
                       { return c >= 0 && static_cast<std::size_t>(c) < vertices; });
}

Result<WrittenMesh> parse_obj(const std::filesystem::path& path, std::string_view text)
{
    WrittenMesh mesh;
    std::size_t line_number = 0;
    std::string problem;
    const bool parsed = for_lines(
        text, 0,
        [&](std::string_view line)
        {
            ++line_number;
            Tokens tokens(line);
            const std::string_view kind = tokens.next();
            if (kind.empty() || kind[0] == '#')
            {
                return true;
            }
            if (kind == "v")
            {
                Vec3d p;
                if (tokens.number(p[0]) && tokens.number(p[1]) && tokens.number(p[2]) &&
                    tokens.next().empty())
                {
                    mesh.points.push_back(p);
                    return true;
                }
            }
            else if (kind == "f")
            {
                std::array<std::int64_t, 3> corners{};
                if (tokens.number(corners[0]) && tokens.number(corners[1]) &&
                    tokens.number(corners[2]) && tokens.next().empty())
                {
                    for (auto& c : corners)
                    {
                        --c;
                    }
                    if (valid_triangle(corners, mesh.points.size()))
                    {
                        mesh.triangles.push_back({static_cast<std::uint32_t>(corners[0]),
                                                  static_cast<std::uint32_t>(corners[1]),
                                                  static_cast<std::uint32_t>(corners[2])});
                        return true;
                    }
                }
            }
            problem = "line " + std::to_string(line_number) + ": unexpected '" +
                      std::string(line.substr(0, 40)) + "'";
            return false;
        });
    if (!parsed)
    {
        return parse_error(path, problem);
    }
    return mesh;
}

struct PlyHeader
{
    bool binary = true;
    std::size_t vertices = 0;
    std::size_t faces = 0;
    std::size_t body = 0;  // offset of the first byte after end_header
};

Result<PlyHeader> parse_ply_header(const std::filesystem::path& path, std::string_view text)
{
    static constexpr std::string_view kEnd = "end_header\n";
    const auto end = text.find(kEnd);
    if (text.rfind("ply\n", 0) != 0 || end == std::string_view::npos)
    {
        return parse_error(path, "no PLY header");
    }
    PlyHeader header;
    header.body = end + kEnd.size();
    std::vector<std::string> layout;
    std::string problem;
    const bool parsed =
        for_lines(text.substr(0, end), 4,
                  [&](std::string_view line)
                  {
                      Tokens tokens(line);
                      const std::string_view kind = tokens.next();
                      if (kind == "comment")
                      {
                          return true;
                      }
                      if (kind == "format")
                      {
                          const std::string_view name = tokens.next();
                          header.binary = name == "binary_little_endian";
                          if (!header.binary && name != "ascii")
                          {
                              problem = "format " + std::string(name);
                              return false;
                          }
                          return true;
                      }
                      if (kind == "element")
                      {
                          const std::string name(tokens.next());
                          std::size_t count = 0;
                          if (!tokens.number(count) || (name != "vertex" && name != "face"))
                          {
                              problem = "element '" + std::string(line) + "'";
                              return false;
                          }
                          (name == "vertex" ? header.vertices : header.faces) = count;
                          layout.push_back(name);
                          return true;
                      }
                      layout.emplace_back(line);
                      return true;
                  });
    const std::vector<std::string> expected{"vertex",
                                            "property double x",
                                            "property double y",
                                            "property double z",
                                            "face",
                                            "property list uchar int vertex_indices"};
    if (!parsed)
    {
        return parse_error(path, problem);
    }
    if (layout != expected)
    {
        return parse_error(path, "unexpected PLY elements or properties");
    }
    return header;
}

Result<WrittenMesh> parse_ply(const std::filesystem::path& path, std::string_view text)
{
    auto header = parse_ply_header(path, text);
    if (!header)
    {
        return header.status;
    }
    WrittenMesh mesh;
    mesh.points.reserve(header->vertices);
    mesh.triangles.reserve(header->faces);
    const std::string_view body = text.substr(header->body);
    if (header->binary)
    {
        constexpr std::size_t kVertexBytes = 3 * sizeof(double);
        constexpr std::size_t kFaceBytes = 1 + 3 * sizeof(std::int32_t);
        if (body.size() != header->vertices * kVertexBytes + header->faces * kFaceBytes)
        {
            return parse_error(path, "body size does not match the header's counts");
        }
        const char* at = body.data();
        for (std::size_t v = 0; v < header->vertices; ++v, at += kVertexBytes)
        {
            mesh.points.emplace_back(from_le<double>(at), from_le<double>(at + 8),
                                     from_le<double>(at + 16));
        }
        for (std::size_t f = 0; f < header->faces; ++f, at += kFaceBytes)
        {
            const std::array<std::int64_t, 3> corners{from_le<std::int32_t>(at + 1),
                                                      from_le<std::int32_t>(at + 5),
                                                      from_le<std::int32_t>(at + 9)};
            if (at[0] != 3 || !valid_triangle(corners, header->vertices))
            {
                return parse_error(path, "face " + std::to_string(f) + ": not a valid triangle");
            }
            mesh.triangles.push_back({static_cast<std::uint32_t>(corners[0]),
                                      static_cast<std::uint32_t>(corners[1]),
                                      static_cast<std::uint32_t>(corners[2])});
        }
        return mesh;
    }
    std::size_t record = 0;
    std::string problem;
    const bool parsed =
        for_lines(body, 0,
                  [&](std::string_view line)
                  {
                      Tokens tokens(line);
                      if (record < header->vertices)
                      {
                          Vec3d p;
                          if (!tokens.number(p[0]) || !tokens.number(p[1]) || !tokens.number(p[2]))
                          {
                              problem = "vertex " + std::to_string(record) + ": not three numbers";
                              return false;
                          }
                          mesh.points.push_back(p);
                      }
                      else
                      {
                          int count = 0;
                          std::array<std::int64_t, 3> corners{};
                          if (!tokens.number(count) || count != 3 || !tokens.number(corners[0]) ||
                              !tokens.number(corners[1]) || !tokens.number(corners[2]) ||
                              !valid_triangle(corners, header->vertices))
                          {
                              problem = "face " + std::to_string(record - header->vertices) +
                                        ": not a valid triangle";
                              return false;
                          }
                          mesh.triangles.push_back({static_cast<std::uint32_t>(corners[0]),
                                                    static_cast<std::uint32_t>(corners[1]),
                                                    static_cast<std::uint32_t>(corners[2])});
                      }
                      ++record;
                      return true;
                  });
    if (!parsed)
    {
        return parse_error(path, problem);
    }
    if (mesh.points.size() != header->vertices || mesh.triangles.size() != header->faces)
    {
        return parse_error(path, "fewer records than the header's counts");
    }
    return mesh;
}

}  // namespace

Result<WrittenMesh> read_written_mesh(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        return Status::error(Errc::io_error, path.string() + ": cannot open");
    }
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    switch (format_from_path(path))
    {
        case MeshFormat::obj:
            return parse_obj(path, text);
        case MeshFormat::ply:
            return parse_ply(path, text);
        default:
            return Status::error(Errc::unknown_format, path.string() + ": neither .obj nor .ply");
    }
}

Result<StreamedMeshFile> StreamedMeshFile::open(const std::filesystem::path& path,
                                                MeshFormat format, bool binary,
                                                std::size_t vertices, std::size_t faces,
                                                std::string_view frame)
{
    StreamedMeshFile file;
    file.path_ = path;
    file.format_ = format;
    file.binary_ = binary;
    file.vertices_expected_ = vertices;
    file.faces_expected_ = faces;
    if (format != MeshFormat::obj && format != MeshFormat::ply)
    {
        return Status::error(Errc::unknown_format, path.string() + ": neither .obj nor .ply");
    }
    if (format == MeshFormat::ply &&
        vertices > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    {
        return file.fail("more vertices than PLY's int indices hold");
    }
    file.vertex_file_ = create_temp_for(path, "tmp", file.vertex_temp_);
    file.face_file_ =
        file.vertex_file_ == nullptr ? nullptr : create_temp_for(path, "faces", file.face_temp_);
    if (file.face_file_ == nullptr)
    {
        return file.fail(errno == EEXIST ? "no free temporary file name"
                                         : std::generic_category().message(errno));
    }
    std::string header;
    if (format == MeshFormat::obj)
    {
        append_obj_header(header, vertices, faces);
    }
    else
    {
        std::string comment = "citylod mesh, ";
        comment += frame;
        append_ply_header(
            header, {.binary = binary, .vertices = vertices, .faces = faces, .comment = comment});
    }
    if (std::fwrite(header.data(), 1, header.size(), file.vertex_file_) != header.size())
    {
        return file.fail(std::generic_category().message(errno));
    }
    return file;
}

StreamedMeshFile::StreamedMeshFile(StreamedMeshFile&& other) noexcept
    : path_(std::move(other.path_)),
      vertex_temp_(std::move(other.vertex_temp_)),
      face_temp_(std::move(other.face_temp_)),
      vertex_file_(std::exchange(other.vertex_file_, nullptr)),
      face_file_(std::exchange(other.face_file_, nullptr)),
      format_(other.format_),
      binary_(other.binary_),
      vertices_expected_(other.vertices_expected_),
      faces_expected_(other.faces_expected_),
      vertices_(other.vertices_),
      faces_(other.faces_)
{
    other.vertex_temp_.clear();
    other.face_temp_.clear();
}

StreamedMeshFile::~StreamedMeshFile()
{
    discard();
}

void StreamedMeshFile::discard()
{
    for (std::FILE** file : {&vertex_file_, &face_file_})
    {
        if (*file != nullptr)
        {
            std::fclose(*file);
            *file = nullptr;
        }
    }
    std::error_code ignored;
    for (std::filesystem::path* temp : {&vertex_temp_, &face_temp_})
    {
        if (!temp->empty())
        {
            std::filesystem::remove(*temp, ignored);
            temp->clear();
        }
    }
}

Status StreamedMeshFile::fail(const std::string& reason)
{
    discard();
    return Status::error(Errc::io_error, path_.string() + ": cannot write: " + reason);
}

Status StreamedMeshFile::add(const WrittenMesh& part, const Vec3d& offset)
{
    if (vertex_file_ == nullptr)
    {
        return Status::error(Errc::io_error, path_.string() + ": cannot write: already closed");
    }
    const bool ply = format_ == MeshFormat::ply;
    std::string bytes;
    bytes.reserve(part.points.size() * (ply && binary_ ? 24 : 64));
    for (const Vec3d& point : part.points)
    {
        const Vec3d p = point + offset;
        if (ply)
        {
            append_ply_vertex(bytes, binary_, p);
        }
        else
        {
            append_obj_vertex(bytes, p);
        }
    }
    if (std::fwrite(bytes.data(), 1, bytes.size(), vertex_file_) != bytes.size())
    {
        return fail(std::generic_category().message(errno));
    }
    bytes.clear();
    for (const auto& triangle : part.triangles)
    {
        const std::array<std::size_t, 3> corners{vertices_ + triangle[0], vertices_ + triangle[1],
                                                 vertices_ + triangle[2]};
        if (ply)
        {
            append_ply_face(bytes, binary_, corners);
        }
        else
        {
            append_obj_face(bytes, corners);
        }
    }
    if (std::fwrite(bytes.data(), 1, bytes.size(), face_file_) != bytes.size())
    {
        return fail(std::generic_category().message(errno));
    }
    vertices_ += part.points.size();
    faces_ += part.triangles.size();
    return Status::success();
}

Status StreamedMeshFile::commit()
{
    if (vertex_file_ == nullptr)
    {
        return Status::error(Errc::io_error, path_.string() + ": cannot write: already closed");
    }
    if (vertices_ != vertices_expected_ || faces_ != faces_expected_)
    {
        discard();
        return Status::error(Errc::parse_error,
                             path_.string() + ": the parts hold " + std::to_string(vertices_) +
                                 " vertices and " + std::to_string(faces_) +
                                 " faces, the manifest " + std::to_string(vertices_expected_) +
                                 " and " + std::to_string(faces_expected_));
    }
    if (std::fflush(face_file_) != 0)
    {
        return fail(std::generic_category().message(errno));
    }
    std::fclose(face_file_);
    face_file_ = std::fopen(face_temp_.c_str(), "rb");
    if (face_file_ == nullptr)
    {
        return fail(std::generic_category().message(errno));
    }
    std::vector<char> chunk(1 << 20);
    for (std::size_t read = 0; (read = std::fread(chunk.data(), 1, chunk.size(), face_file_)) > 0;)
    {
        if (std::fwrite(chunk.data(), 1, read, vertex_file_) != read)
        {
            return fail(std::generic_category().message(errno));
        }
    }
    if (std::ferror(face_file_) != 0)
    {
        return fail("cannot read back its faces");
    }
    const bool flushed = std::fflush(vertex_file_) == 0;
    const bool closed = std::fclose(vertex_file_) == 0;
    vertex_file_ = nullptr;
    if (!flushed || !closed)
    {
        return fail(std::generic_category().message(errno));
    }
    std::error_code error;
    std::filesystem::rename(vertex_temp_, path_, error);
    if (error)
    {
        return fail(error.message());
    }
    vertex_temp_.clear();
    discard();
    return Status::success();
}

}  // namespace citylod::scheduler::detail

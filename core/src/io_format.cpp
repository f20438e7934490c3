// Mesh format names and detection from the file extension.

#include <cctype>
#include <string>

#include "citylod/core/io.h"

namespace citylod
{

const char* to_string(MeshFormat format)
{
    switch (format)
    {
        case MeshFormat::unknown:
            return "unknown";
        case MeshFormat::obj:
            return "obj";
        case MeshFormat::ply:
            return "ply";
        case MeshFormat::off:
            return "off";
        case MeshFormat::stl:
            return "stl";
    }
    return "unknown";
}

MeshFormat format_from_path(const std::filesystem::path& path)
{
    std::string extension = path.extension().string();
    for (char& c : extension)
    {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    if (extension == ".obj")
    {
        return MeshFormat::obj;
    }
    if (extension == ".ply")
    {
        return MeshFormat::ply;
    }
    if (extension == ".off")
    {
        return MeshFormat::off;
    }
    if (extension == ".stl")
    {
        return MeshFormat::stl;
    }
    return MeshFormat::unknown;
}

}  // namespace citylod

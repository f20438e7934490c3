#pragma once
// The real reconstructions the core tests run on (../shared/data/a_real_meshes/, SOURCES.md there).

#include <cctype>
#include <filesystem>
#include <string>

namespace citylod::testing
{

//! Paths relative to CITYLOD_SHARED_DATA_DIR.
inline constexpr const char* kRealMeshes[] = {"a_real_meshes/easy3d/building.off",
                                              "a_real_meshes/cgal/b9_mesh.off",
                                              "a_real_meshes/sum_helsinki/tiny_test_c.ply"};

//! A test name for a real mesh: its file stem, with '_' for every character GoogleTest does not
//! take in a name.
inline std::string real_mesh_test_name(const std::filesystem::path& path)
{
    std::string id;
    for (const char c : path.stem().string())
    {
        id += std::isalnum(static_cast<unsigned char>(c)) != 0 ? c : '_';
    }
    return id;
}

}  // namespace citylod::testing

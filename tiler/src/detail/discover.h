#pragma once
// Finding the tiles of a city input and the folders that may hold its georeference sidecars.

#include <filesystem>
#include <string>
#include <vector>

#include "citylod/core/status.h"

namespace citylod::tiler::detail
{

struct DiscoveredTile
{
    std::string name;
    std::filesystem::path mesh_path;            //!< the finest level
    std::vector<std::filesystem::path> levels;  //!< every level found, finest first
};

struct DiscoveredInput
{
    bool single_file = false;
    std::vector<DiscoveredTile> tiles;  //!< sorted by name
    //! Where sidecars may be, nearest first. A file: its folder and up to two parents (a tile
    //! folder in Data/ sits two levels below the export's metadata.xml). A folder: its Data/
    //! folder, itself, and its parent only when it is a Data/ folder.
    std::vector<std::filesystem::path> sidecar_folders;
};

//! A mesh file is one tile named after its stem. A folder's tiles are the mesh files (any format
//! core reads) directly in it or in its Data/ subfolder, and in their immediate subfolders whose
//! file stems are the subfolder's name (ContextCapture / DJI Terra:
//! Tile_+000_+001/Tile_+000_+001.obj). Files "<tile>_L<n>.<ext>" are LOD levels of <tile>; the
//! finest is the file without a level suffix, else the highest level n. \return io_error /
//! unknown_format naming the path when the input is missing, not a mesh, or holds no tile.
[[nodiscard]] Result<DiscoveredInput> discover_input(const std::filesystem::path& input);

//! Splits "<name>_L<digits>" into name and level; false (name = stem) when there is no suffix.
[[nodiscard]] bool split_level_suffix(const std::string& stem, std::string& name, int& level);

}  // namespace citylod::tiler::detail

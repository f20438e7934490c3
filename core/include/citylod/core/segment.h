#pragma once
//! \file segment.h
//! Stage 2: planar structure extraction (Li & Nan 2021, section 3.2, Algorithm 1): region growing
//! on the filtered normals, the region adjacency graph, small-region reassignment (eq. 6),
//! coplanar merging, least-squares planes and contour edges.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod
{

struct SegmentParams
{
    double angle_tolerance_deg = 15.0;  //!< region growing tolerance; the paper's experiments use 15 deg
    // Thresholds below are 0 = automatic (scaled from the mesh); the values used land in SegmentStats.
    double min_region_area_m2 = 0.0;    //!< regions smaller than this are reassigned (eq. 6)
    double fit_threshold_m = 0.0;       //!< mean vertex-plane distance allowed for a reassignment
    double merge_angle_deg = 0.0;       //!< adjacent regions within this angle ...
    double merge_offset_m = 0.0;        //!< ... and this offset are merged
    bool project_contours = true;       //!< move contour vertices onto plane intersection lines / corners
};

struct Region
{
    Plane plane;           //!< least-squares (area-weighted) plane, unit normal along the faces' normals
    double area_m2 = 0.0;
    std::size_t faces = 0;
};

struct SegmentStats
{
    std::size_t coarse_regions = 0;     //!< after region growing
    std::size_t small_regions_reassigned = 0;
    std::size_t small_regions_ungrouped = 0;
    std::size_t regions_merged = 0;     //!< coplanar merges
    std::size_t ungrouped_faces = 0;
    std::size_t contour_edges = 0;
    std::size_t contour_vertices_projected = 0;
    std::size_t corner_vertices_projected = 0;
    // The thresholds actually used (after automatic scaling).
    double angle_tolerance_deg = 0.0;
    double min_region_area_m2 = 0.0;
    double fit_threshold_m = 0.0;
    double merge_angle_deg = 0.0;
    double merge_offset_m = 0.0;
    double seconds = 0.0;
};

//! The planar structure of a mesh. Face and vertex indices are OpenMesh indices of the mesh that was
//! segmented (no garbage collection in between).
struct Structure
{
    std::vector<std::int32_t> face_region;            //!< per face: region index, -1 = ungrouped
    std::vector<Region> regions;
    std::vector<std::pair<std::int32_t, std::int32_t>> region_graph;  //!< adjacent pairs (a < b), sorted
    std::vector<std::uint32_t> contour_edges;         //!< edge indices whose faces are in different regions
    SegmentStats stats;
};

[[nodiscard]] Status validate(const SegmentParams& params);

//! Segments \p mesh. \p face_normals are the filtered normals (FilterReport::face_normals); when empty the
//! current face normals are used. With params.project_contours the mesh's contour vertices are moved.
[[nodiscard]] Result<Structure> segment(Mesh& mesh, std::span<const Vec3d> face_normals,
                                        const SegmentParams& params = {});

}  // namespace citylod

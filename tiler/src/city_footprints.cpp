// The `footprints` split: each building is the part of the city surface inside its footprint
// prism, clipped exactly (overlay.h); what no footprint owns is the remainder of its tile.

#include <algorithm>
#include <limits>
#include <map>

#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include "detail/city_impl.h"
#include "detail/overlay.h"

namespace citylod::tiler::detail
{
namespace
{

std::array<double, 4> rings_bbox(const std::vector<Ring>& rings)
{
    std::array<double, 4> box{
        std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (const Ring& ring : rings)
    {
        for (const Point2& p : ring.points)
        {
            box[0] = std::min(box[0], p[0]);
            box[1] = std::min(box[1], p[1]);
            box[2] = std::max(box[2], p[0]);
            box[3] = std::max(box[3], p[1]);
        }
    }
    return box;
}

//! The extent a footprint can claim: its buffer when it has one.
std::array<double, 4> claim_bbox(const Footprint& footprint)
{
    return rings_bbox(footprint.buffer_rings.empty() ? footprint.rings : footprint.buffer_rings);
}

bool triangle_overlaps(const Vec3d& a, const Vec3d& b, const Vec3d& c,
                       const std::array<double, 4>& box)
{
    const double margin = kOnOutline_m + 2.0 * kOnLine_m;
    return std::max({a[0], b[0], c[0]}) >= box[0] - margin &&
           std::min({a[0], b[0], c[0]}) <= box[2] + margin &&
           std::max({a[1], b[1], c[1]}) >= box[1] - margin &&
           std::min({a[1], b[1], c[1]}) <= box[3] + margin;
}

}  // namespace

Status CityImpl::index_footprints()
{
    Result<FootprintSet> set = read_footprints(spec_.footprints, spec_.footprint_id_field,
                                               spec_.footprint_margin_m, georef_);
    if (!set)
    {
        return set.status;
    }
    warnings_.insert(warnings_.end(), set->warnings.begin(), set->warnings.end());
    std::vector<Footprint>& footprints = set->footprints;
    cells_ = CellIndex(footprint_cells(footprints));

    // Which footprints hold faces (whole or clipped pieces), the height range of those faces and
    // the tiles they come from: the tiles are overlaid in parallel (most of opening a city after
    // decoding), each into its own claims, which are then summed in tile order.
    struct Claim
    {
        std::size_t faces = 0;
        double zmin = std::numeric_limits<double>::infinity();
        double zmax = -std::numeric_limits<double>::infinity();
    };
    std::vector<std::map<std::int32_t, Claim>> tile_claims(tiles_.size());
    std::vector<Status> tile_status(tiles_.size());
    tbb::parallel_for(
        std::size_t{0}, tiles_.size(),
        [&](std::size_t t)
        {
            Result<std::shared_ptr<const TileData>> data = tile(t);
            if (!data)
            {
                tile_status[t] = data.status;
                return;
            }
            const TileSoup& soup = (*data)->soup;
            std::map<std::int32_t, Claim>& claims = tile_claims[t];
            std::vector<Piece> pieces;
            for (const Triangle& tri : soup.triangles)
            {
                pieces.clear();
                overlay_triangle(soup.points[tri[0]], soup.points[tri[1]], soup.points[tri[2]],
                                 cells_, pieces);
                for (const Piece& piece : pieces)
                {
                    if (piece.owner < 0)
                    {
                        continue;
                    }
                    Claim& claim = claims[piece.owner];
                    ++claim.faces;
                    for (const Vec3d& p : piece.polygon)
                    {
                        claim.zmin = std::min(claim.zmin, p[2]);
                        claim.zmax = std::max(claim.zmax, p[2]);
                    }
                }
            }
        },
        tbb::simple_partitioner());
    std::vector<std::size_t> faces(footprints.size(), 0);
    std::vector<double> zmin(footprints.size(), std::numeric_limits<double>::infinity());
    std::vector<double> zmax(footprints.size(), -std::numeric_limits<double>::infinity());
    std::vector<std::vector<std::uint32_t>> contributing(footprints.size());
    for (std::size_t t = 0; t < tiles_.size(); ++t)
    {
        if (!tile_status[t])
        {
            return tile_status[t];
        }
        for (const auto& [owner, claim] : tile_claims[t])
        {
            const auto o = static_cast<std::size_t>(owner);
            faces[o] += claim.faces;
            zmin[o] = std::min(zmin[o], claim.zmin);
            zmax[o] = std::max(zmax[o], claim.zmax);
            contributing[o].push_back(static_cast<std::uint32_t>(t));
        }
    }
    // Footprints without any face are dropped before anything is clipped for good, so they
    // claim nothing; no piece of the others changes owner by this, none was inside them.
    std::vector<Footprint> kept;
    std::vector<std::size_t> kept_faces;
    std::vector<std::array<double, 2>> kept_z;
    std::vector<std::vector<std::uint32_t>> kept_tiles;
    std::vector<std::string> empty;
    for (std::size_t i = 0; i < footprints.size(); ++i)
    {
        if (faces[i] == 0)
        {
            empty.push_back(footprints[i].id);
            continue;
        }
        kept.push_back(std::move(footprints[i]));
        kept_faces.push_back(faces[i]);
        kept_z.push_back({zmin[i], zmax[i]});
        kept_tiles.push_back(std::move(contributing[i]));
    }
    if (!empty.empty())
    {
        std::string list;
        for (std::size_t k = 0; k < empty.size() && k < 5; ++k)
        {
            list += (k == 0 ? "" : ", ") + empty[k];
        }
        warnings_.push_back(spec_.footprints.string() + ": " + std::to_string(empty.size()) +
                            " footprints have no mesh face inside and were skipped (" + list +
                            (empty.size() > 5 ? ", ..." : "") + ")");
    }
    footprints_ = std::move(kept);
    cells_ = CellIndex(footprint_cells(footprints_));

    std::vector<BuildingEntry> all;
    for (std::size_t i = 0; i < footprints_.size(); ++i)
    {
        const Footprint& footprint = footprints_[i];
        const std::array<double, 4> box = claim_bbox(footprint);
        BuildingEntry entry;
        entry.ref.id = footprint.id;
        entry.ref.attributes = footprint.attributes;
        entry.box = Box3{box[0], box[1], kept_z[i][0], box[2], box[3], kept_z[i][1]};
        for (std::size_t k = 0; k < 3; ++k)
        {
            entry.ref.bbox[k] = entry.box[k] + georef_.origin[k];
            entry.ref.bbox[k + 3] = entry.box[k + 3] + georef_.origin[k];
        }
        // Loads read every tile near the footprint (a neighbour tile may share vertices with it
        // without holding any of its faces); source_tiles lists those that hold faces.
        for (std::size_t t = 0; t < tiles_.size(); ++t)
        {
            if (boxes_overlap_xy(tile_boxes_[t], entry.box, weld_tolerance_ + kOnOutline_m))
            {
                entry.tiles.push_back(static_cast<std::uint32_t>(t));
            }
        }
        for (const std::uint32_t t : kept_tiles[i])
        {
            entry.ref.source_tiles.push_back(tiles_[t].name);
        }
        std::sort(entry.ref.source_tiles.begin(), entry.ref.source_tiles.end());
        entry.ref.face_estimate = kept_faces[i];
        entry.ref.reference_point = {footprint.reference[0] + georef_.origin[0],
                                     footprint.reference[1] + georef_.origin[1], entry.ref.bbox[2]};
        entry.ref.owner_tile = owner_tile(footprint.reference[0], footprint.reference[1]);
        all.push_back(std::move(entry));
    }
    all_ = std::move(all);
    return Status::success();
}

Result<BuildingMesh> CityImpl::load_footprint_building(const BuildingEntry& entry,
                                                       std::int32_t index) const
{
    const std::array<double, 4> box = claim_bbox(footprints_[static_cast<std::size_t>(index)]);
    BuildingSoup soup;
    std::vector<Piece> pieces;
    std::vector<std::array<Vec3d, 3>> triangles;
    for (const std::uint32_t t : entry.tiles)
    {
        Result<std::shared_ptr<const TileData>> data = tile(t);
        if (!data)
        {
            return data.status;
        }
        const TileData& d = **data;
        const double margin = kOnOutline_m + 2.0 * kOnLine_m;
        for (const std::uint32_t f :
             d.grid.query(box[0] - margin, box[1] - margin, box[2] + margin, box[3] + margin))
        {
            const Triangle& tri = d.soup.triangles[f];
            const Vec3d& a = d.soup.points[tri[0]];
            const Vec3d& b = d.soup.points[tri[1]];
            const Vec3d& c = d.soup.points[tri[2]];
            if (!triangle_overlaps(a, b, c, box))
            {
                continue;
            }
            pieces.clear();
            overlay_triangle(a, b, c, cells_, pieces);
            for (const Piece& piece : pieces)
            {
                if (piece.owner != index)
                {
                    for (const Vec3d& p : piece.polygon)
                    {
                        soup.lock(p);
                    }
                    continue;
                }
                triangles.clear();
                triangulate_piece(piece.polygon, triangles);
                for (const auto& corners : triangles)
                {
                    soup.add_triangle(corners[0], corners[1], corners[2]);
                }
            }
        }
    }
    return soup.finish("building " + entry.ref.id, georef_.origin, false);
}

Result<BuildingMesh> CityImpl::load_footprint_remainder(std::size_t t) const
{
    Result<std::shared_ptr<const TileData>> data = tile(t);
    if (!data)
    {
        return data.status;
    }
    const TileData& d = **data;
    BuildingSoup soup;
    std::vector<Piece> pieces;
    std::vector<std::array<Vec3d, 3>> triangles;
    for (const Triangle& tri : d.soup.triangles)
    {
        pieces.clear();
        overlay_triangle(d.soup.points[tri[0]], d.soup.points[tri[1]], d.soup.points[tri[2]],
                         cells_, pieces);
        for (const Piece& piece : pieces)
        {
            if (piece.owner >= 0)
            {
                for (const Vec3d& p : piece.polygon)
                {
                    soup.lock(p);
                }
                continue;
            }
            triangles.clear();
            triangulate_piece(piece.polygon, triangles);
            for (const auto& corners : triangles)
            {
                soup.add_triangle(corners[0], corners[1], corners[2]);
            }
        }
    }
    for (const SeamVertex& welded : d.seam)
    {
        soup.lock(d.soup.points[welded.vertex]);
    }
    return soup.finish("remainder of " + tiles_[t].name, georef_.origin, true);
}

}  // namespace citylod::tiler::detail

// City::open: discovery, georeference, the pass over the tiles (statistics, borders, terrain),
// seam welding, the strategy's index and the per-tile selection.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>

#include "citylod/tiler/georef.h"
#include "citylod/tiler/in_order.h"

#include "detail/city_impl.h"
#include "detail/discover.h"
#include "detail/soup_components.h"
#include "detail/tile_overlap.h"

namespace citylod::tiler
{

const char* to_string(SplitStrategy strategy)
{
    return strategy == SplitStrategy::footprints ? "footprints" : "components";
}

Status validate(const CityInputSpec& spec)
{
    const auto bad = [](const std::string& field, const std::string& problem)
    { return Status::error(Errc::bad_params, field + ": " + problem); };
    const auto non_negative = [](double value) { return std::isfinite(value) && value >= 0.0; };
    if (spec.input.empty())
    {
        return bad("input", "no input mesh or folder given");
    }
    if (spec.split == SplitStrategy::footprints && spec.footprints.empty())
    {
        return bad("footprints", "the footprints split needs a footprint file");
    }
    if (!non_negative(spec.footprint_margin_m))
    {
        return bad("footprint_margin_m", "must be finite and >= 0");
    }
    if (!non_negative(spec.weld_tolerance_m))
    {
        return bad("weld_tolerance_m", "must be finite and >= 0 (0 = derived)");
    }
    if (!non_negative(spec.min_component_area_m2))
    {
        return bad("min_component_area_m2", "must be finite and >= 0 (0 = derived)");
    }
    if (!non_negative(spec.ground_height_m))
    {
        return bad("ground_height_m", "must be finite and >= 0");
    }
    if (!std::isfinite(spec.ground_max_slope_deg) || spec.ground_max_slope_deg < 0.0 ||
        spec.ground_max_slope_deg > 90.0)
    {
        return bad("ground_max_slope_deg", "must be in [0, 90]");
    }
    if (!std::isfinite(spec.ground_cell_m) || spec.ground_cell_m <= 0.0)
    {
        return bad("ground_cell_m", "must be finite and > 0");
    }
    if (!std::isfinite(spec.ground_window_m) || spec.ground_window_m < spec.ground_cell_m)
    {
        return bad("ground_window_m", "must be finite and >= ground_cell_m");
    }
    if (spec.origin)
    {
        for (double value : *spec.origin)
        {
            if (!std::isfinite(value))
            {
                return bad("origin", "must be three finite numbers");
            }
        }
    }
    if (spec.only_bbox)
    {
        const auto& b = *spec.only_bbox;
        if (!std::all_of(b.begin(), b.end(), [](double v) { return std::isfinite(v); }) ||
            b[0] >= b[2] || b[1] >= b[3])
        {
            return bad("bbox", "must be minx,miny,maxx,maxy with min < max");
        }
    }
    return Status::success();
}

Result<std::shared_ptr<const City>> City::open(const CityInputSpec& spec)
{
    try
    {
        return detail::CityImpl::create(spec);
    }
    catch (const std::bad_alloc&)
    {
        return Status::error(Errc::io_error, spec.input.string() + ": out of memory");
    }
    catch (const std::exception& error)
    {
        return Status::error(Errc::io_error, spec.input.string() + ": " + error.what());
    }
}

namespace detail
{

std::size_t TileData::bytes() const
{
    return soup.bytes() + component.capacity() * sizeof(std::int32_t) +
           (component_offsets.capacity() + component_faces.capacity()) * sizeof(std::uint32_t) +
           vertex_mixed.capacity() + grid.bytes() + seam.capacity() * sizeof(SeamVertex);
}

Result<std::shared_ptr<const City>> CityImpl::create(const CityInputSpec& spec)
{
    Status status = validate(spec);
    if (!status)
    {
        return status;
    }
    Result<DiscoveredInput> input = discover_input(spec.input);
    if (!input)
    {
        return input.status;
    }
    Result<GeoReference> georef = resolve_georeference(spec, input->sidecar_folders);
    if (!georef)
    {
        return georef.status;
    }
    auto city = std::shared_ptr<CityImpl>(new CityImpl());
    city->spec_ = spec;
    city->georef_ = *georef;
    city->terrain_ = TerrainGrid(spec.ground_cell_m);
    for (const DiscoveredTile& tile : input->tiles)
    {
        TileRef ref;
        ref.name = tile.name;
        ref.mesh_path = tile.mesh_path;
        city->tiles_.push_back(ref);
    }
    CityImpl* raw = city.get();
    city->spill_ = std::make_unique<TileSpill>(city->tiles_.size());
    city->cache_ = std::make_unique<TileCache<TileData>>(
        spec.tile_cache_bytes, [raw](std::size_t tile) { return raw->decode(tile); },
        [](const TileData& data) { return data.bytes(); });
    status = city->index_tiles();
    if (!status)
    {
        return status;
    }
    status = spec.split == SplitStrategy::components ? city->index_components()
                                                     : city->index_footprints();
    if (!status)
    {
        return status;
    }
    std::set<std::string> known;
    for (const TileRef& tile : city->tiles_)
    {
        known.insert(tile.name);
    }
    for (const std::string& name : spec.only_tiles)
    {
        if (known.count(name) == 0)
        {
            return Status::error(Errc::bad_params, spec.input.string() + ": unknown tile '" + name +
                                                       "' in the tile selection");
        }
    }
    city->select_buildings(std::move(city->all_));
    return std::shared_ptr<const City>(std::move(city));
}

Result<std::vector<SeamVertex>> CityImpl::seam_of(std::size_t tile) const
{
    if (tile >= seam_spilled_.size())
    {
        return std::vector<SeamVertex>{};
    }
    if (seam_spilled_[tile] == 0)
    {
        return unspilled_seams_[tile];
    }
    std::optional<std::vector<SeamVertex>> seam = spill_->get_seam(tile);
    if (!seam)
    {
        return Status::error(Errc::io_error, tiles_[tile].name +
                                                 ": cannot read its welded border back from the "
                                                 "scratch file in the system temp folder");
    }
    return std::move(*seam);
}

Status CityImpl::apply_weld(std::size_t tile, TileData& data) const
{
    Result<std::vector<SeamVertex>> seam = seam_of(tile);
    if (!seam)
    {
        return seam.status;
    }
    for (const SeamVertex& welded : *seam)
    {
        data.soup.points[welded.vertex] = welded.position;
    }
    data.seam = std::move(*seam);
    return Status::success();
}

// Borders go to the scratch file as the open pass reads them and come back one sweep front at a
// time: the weld holds the tiles a later tile can still reach, not the city.
Status CityImpl::weld(std::vector<std::optional<TileBorder>>& unspilled_borders)
{
    seam_spilled_.assign(tiles_.size(), 0);
    unspilled_seams_.assign(tiles_.size(), {});
    Status failure = Status::success();
    const BorderReader read = [&](std::size_t tile) -> TileBorder
    {
        if (unspilled_borders[tile])
        {
            return std::move(*unspilled_borders[tile]);
        }
        if (std::optional<TileBorder> border = spill_->get_border(tile))
        {
            return std::move(*border);
        }
        // Spilled but not readable back: the tile file again (the border is its soup's).
        Result<TileSoup> soup = load_tile_soup(tiles_[tile].mesh_path);
        TileBorder border;
        if (!soup)
        {
            if (failure)
            {
                failure = soup.status;
            }
            return border;
        }
        border.vertices = soup->boundary_vertices;
        for (std::uint32_t v : soup->boundary_vertices)
        {
            border.positions.push_back(soup->points[v]);
        }
        return border;
    };
    const SeamTileSink keep = [&](std::size_t tile, std::vector<SeamVertex>&& seam)
    {
        if (spill_->put_seam(tile, seam))
        {
            seam_spilled_[tile] = 1;
        }
        else
        {
            seam.shrink_to_fit();
            unspilled_seams_[tile] = std::move(seam);
        }
    };
    cluster_member_offsets_.assign(1, 0);
    cluster_members_.clear();
    SeamClusterSink list_members;
    if (spec_.split == SplitStrategy::components)
    {
        list_members = [&](std::uint32_t, std::span<const SeamMember> members)
        {
            cluster_members_.insert(cluster_members_.end(), members.begin(), members.end());
            cluster_member_offsets_.push_back(static_cast<std::uint32_t>(cluster_members_.size()));
        };
    }
    weld_stats_ = weld_seams(tile_boxes_, weld_tolerance_, read, keep, list_members);
    unspilled_borders.clear();
    unspilled_borders.shrink_to_fit();
    return failure;
}

void CityImpl::derive(TileData& data) const
{
    const TileSoup& soup = data.soup;
    if (spec_.split == SplitStrategy::footprints)
    {
        data.grid = TriangleGrid(soup);
        return;
    }
    std::vector<char> keep(soup.triangles.size(), 1);
    if (spec_.split_ground)
    {
        const std::vector<char> ground = ground_faces(
            soup, terrain_, GroundRule{spec_.ground_height_m, spec_.ground_max_slope_deg});
        for (std::size_t f = 0; f < keep.size(); ++f)
        {
            keep[f] = ground[f] != 0 ? 0 : 1;
        }
    }
    std::int32_t count = 0;
    data.component = soup_components(soup, keep, count);
    data.component_offsets.assign(static_cast<std::size_t>(count) + 1, 0);
    for (std::int32_t c : data.component)
    {
        if (c >= 0)
        {
            ++data.component_offsets[static_cast<std::size_t>(c) + 1];
        }
    }
    for (std::size_t c = 0; c < static_cast<std::size_t>(count); ++c)
    {
        data.component_offsets[c + 1] += data.component_offsets[c];
    }
    data.component_faces.resize(data.component_offsets.back());
    std::vector<std::uint32_t> cursor(data.component_offsets.begin(),
                                      data.component_offsets.end() - 1);
    constexpr std::int32_t kUnseen = std::numeric_limits<std::int32_t>::min();
    std::vector<std::int32_t> vertex_component(soup.points.size(), kUnseen);
    data.vertex_mixed.assign(soup.points.size(), 0);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    {
        const std::int32_t c = data.component[f];
        if (c >= 0)
        {
            data.component_faces[cursor[static_cast<std::size_t>(c)]++] =
                static_cast<std::uint32_t>(f);
        }
        for (std::uint32_t v : soup.triangles[f])
        {
            if (vertex_component[v] == kUnseen)
            {
                vertex_component[v] = c;
            }
            else if (vertex_component[v] != c)
            {
                data.vertex_mixed[v] = 1;
            }
        }
    }
}

Result<std::shared_ptr<const TileData>> CityImpl::decode(std::size_t tile) const
{
    auto data = std::make_shared<TileData>();
    std::optional<TileSoup> spilled = spill_ ? spill_->get(tile) : std::nullopt;
    const bool from_spill = spilled.has_value();
    if (from_spill)
    {
        data->soup = std::move(*spilled);
    }
    else
    {
        // Not spilled (no scratch file, a failed write or read): the tile file again.
        Result<TileSoup> soup = load_tile_soup(tiles_[tile].mesh_path);
        if (!soup)
        {
            return soup.status;
        }
        data->soup = std::move(*soup);
    }
    if (Status welded = apply_weld(tile, *data); !welded)
    {
        return welded;
    }
    std::optional<TriangleGrid> grid = from_spill && spec_.split == SplitStrategy::footprints
                                           ? spill_->get_grid(tile)
                                           : std::nullopt;
    if (grid)
    {
        data->grid = std::move(*grid);
    }
    else
    {
        derive(*data);
        if (from_spill && spec_.split == SplitStrategy::footprints)
        {
            spill_->put_grid(tile, data->grid);
        }
    }
    return std::shared_ptr<const TileData>(std::move(data));
}

Result<std::shared_ptr<const TileData>> CityImpl::tile(std::size_t index) const
{
    return cache_->get(index);
}

Status CityImpl::index_tiles()
{
    // Only the borders the scratch file cannot take wait here for the weld.
    std::vector<std::optional<TileBorder>> borders(tiles_.size());
    // The decoded tiles within the cache budget, derived and cached once the weld is known.
    std::vector<std::shared_ptr<TileSoup>> kept(tiles_.size());
    TileStats total;
    tile_boxes_.assign(tiles_.size(), empty_box());
    if (Status read = read_tiles(total, borders, kept); !read)
    {
        return read;
    }
    const double mean_edge =
        total.edge_count > 0 ? total.edge_length_sum / static_cast<double>(total.edge_count) : 0.0;
    weld_tolerance_ =
        spec_.weld_tolerance_m > 0.0 ? spec_.weld_tolerance_m : kWeldEdgeFraction * mean_edge;
    const double mean_face_area =
        total.face_count > 0 ? total.area_sum / static_cast<double>(total.face_count) : 0.0;
    clutter_area_ = spec_.min_component_area_m2 > 0.0 ? spec_.min_component_area_m2
                                                      : kClutterFaceAreas * mean_face_area;
    if (Status welded = weld(borders); !welded)
    {
        return welded;
    }
    if (weld_stats_.ambiguous_clusters > 0)
    {
        warnings_.push_back(spec_.input.string() + ": " +
                            std::to_string(weld_stats_.ambiguous_clusters) +
                            " groups of tile border vertices left unwelded: several vertices of "
                            "one tile within the weld tolerance (" +
                            std::to_string(weld_tolerance_) + " m)");
    }
    if (spec_.split == SplitStrategy::components && spec_.split_ground)
    {
        terrain_.finish(spec_.ground_window_m);
    }
    if (Status cached = cache_derived(kept); !cached)
    {
        return cached;
    }
    return check_overlaps(mean_edge);
}

Status CityImpl::read_tiles(TileStats& total, std::vector<std::optional<TileBorder>>& borders,
                            std::vector<std::shared_ptr<TileSoup>>& kept)
{
    std::size_t kept_bytes = 0;
    // Tiles are decoded in parallel, then folded in tile order: the statistics, the weld and the
    // cache do not depend on the thread count, and at most one tile per thread is decoded and not
    // yet folded (memory: the cache budget plus that). A pipeline rather than batches of one tile
    // per thread: the threads of a batch waited for its slowest tile (a batch's two tiles differed
    // by up to half their time), a pipeline hands a thread the next tile as soon as it is free.
    // Decoding is most of opening a city (a serial index pass held a 5 M-face city's speed-up on 2
    // threads to 1.46x).
    struct DecodedTile
    {
        Result<TileSoup> soup;
        TileStats stats;
    };
    const auto decode_tile = [&](std::size_t t) -> DecodedTile
    {
        DecodedTile decoded{load_tile_soup(tiles_[t].mesh_path), {}};
        // Statistics and the scratch-file copy are per tile, so they run with the decoding rather
        // than in the serial fold. Where a tile lands in the scratch file depends on the threads;
        // what is read back does not.
        if (decoded.soup)
        {
            decoded.stats = tile_stats(*decoded.soup);
            // A tile the scratch file cannot take is read from its mesh file on a cache miss.
            spill_->put(t, *decoded.soup);
        }
        return decoded;
    };
    const auto fold_tile = [&](std::size_t t, DecodedTile&& decoded) -> Status
    {
        Result<TileSoup>& soup = decoded.soup;
        if (!soup)
        {
            return soup.status;
        }
        const TileStats& stats = decoded.stats;
        total.edge_length_sum += stats.edge_length_sum;
        total.edge_count += stats.edge_count;
        total.area_sum += stats.area_sum;
        total.face_count += stats.face_count;
        tile_boxes_[t] = soup->bbox;
        tiles_[t].face_count = soup->triangles.size();
        for (std::size_t k = 0; k < 3; ++k)
        {
            tiles_[t].bbox[k] = soup->bbox[k] + georef_.origin[k];
            tiles_[t].bbox[k + 3] = soup->bbox[k + 3] + georef_.origin[k];
        }
        TileBorder border;
        border.vertices = soup->boundary_vertices;
        border.positions.reserve(soup->boundary_vertices.size());
        for (std::uint32_t v : soup->boundary_vertices)
        {
            border.positions.push_back(soup->points[v]);
        }
        if (!spill_->put_border(t, border))
        {
            borders[t].emplace(std::move(border));
        }
        if (spec_.split == SplitStrategy::components && spec_.split_ground)
        {
            for (const Vec3d& p : soup->points)
            {
                terrain_.add(p);
            }
        }
        if (kept_bytes + soup->bytes() <= spec_.tile_cache_bytes)
        {
            kept_bytes += soup->bytes();
            kept[t] = std::make_shared<TileSoup>(std::move(*soup));
        }
        return Status::success();
    };
    return make_in_parallel_take_in_order<DecodedTile>(tiles_.size(), 1, decode_tile, fold_tile);
}

Status CityImpl::cache_derived(std::vector<std::shared_ptr<TileSoup>>& kept)
{
    // Deriving a tile's grid or components is per tile too: in parallel, at most one tile per
    // thread of derived data beyond the cache's, put in tile order.
    struct DerivedTile
    {
        Status status = Status::success();
        std::shared_ptr<TileData> data;
    };
    const auto derive_tile = [&](std::size_t t) -> DerivedTile
    {
        DerivedTile derived;
        if (kept[t])
        {
            derived.data = std::make_shared<TileData>();
            derived.data->soup = std::move(*kept[t]);
            kept[t].reset();
            derived.status = apply_weld(t, *derived.data);
            if (derived.status)
            {
                derive(*derived.data);
            }
        }
        return derived;
    };
    const auto cache_tile = [&](std::size_t t, DerivedTile&& derived) -> Status
    {
        if (derived.status && derived.data)
        {
            cache_->put(t, std::move(derived.data));
        }
        return derived.status;
    };
    return make_in_parallel_take_in_order<DerivedTile>(tiles_.size(), 1, derive_tile, cache_tile);
}

Status CityImpl::check_overlaps(double mean_edge_m)
{
    const double width = std::max(kOverlapEdges * mean_edge_m, weld_tolerance_);
    for (const BoxOverlap& overlap : box_overlaps(tile_boxes_, width))
    {
        // Boxes overlap on uneven content too (an L-shaped tile): only surface of both tiles in
        // the overlap says that they repeat each other there.
        std::array<std::size_t, 2> faces{};
        for (std::size_t k = 0; k < 2; ++k)
        {
            Result<std::shared_ptr<const TileData>> data = tile(k == 0 ? overlap.a : overlap.b);
            if (!data)
            {
                return data.status;
            }
            faces[k] = faces_inside((*data)->soup, overlap.rect);
        }
        if (faces[0] < kOverlapMinFaces || faces[1] < kOverlapMinFaces)
        {
            continue;
        }
        char size[64];
        std::snprintf(size, sizeof size, "%.2f x %.2f m", overlap.rect[2] - overlap.rect[0],
                      overlap.rect[3] - overlap.rect[1]);
        warnings_.push_back(spec_.input.string() + ": tiles " + tiles_[overlap.a].name + " and " +
                            tiles_[overlap.b].name + " overlap (" + size + ", " +
                            std::to_string(faces[0]) + " and " + std::to_string(faces[1]) +
                            " faces there): the export repeats the surface across their border, "
                            "which the seam weld cannot join, so buildings there may get doubled "
                            "faces; export tiles cut at their borders");
    }
    return Status::success();
}

std::string CityImpl::owner_tile(double x, double y) const
{
    // The tile whose box holds the point (nearest box centre among several), else the nearest
    // box; ties go to the first tile by name.
    std::size_t best = 0;
    double best_key = std::numeric_limits<double>::infinity();
    bool best_inside = false;
    for (std::size_t t = 0; t < tile_boxes_.size(); ++t)
    {
        const Box3& b = tile_boxes_[t];
        const double dx = std::max({b[0] - x, 0.0, x - b[3]});
        const double dy = std::max({b[1] - y, 0.0, y - b[4]});
        const bool inside = dx == 0.0 && dy == 0.0;
        const double key = inside ? std::hypot(x - 0.5 * (b[0] + b[3]), y - 0.5 * (b[1] + b[4]))
                                  : std::hypot(dx, dy);
        if ((inside && !best_inside) || (inside == best_inside && key < best_key))
        {
            best = t;
            best_key = key;
            best_inside = inside;
        }
    }
    return tiles_.empty() ? std::string() : tiles_[best].name;
}

void CityImpl::select_buildings(std::vector<BuildingEntry> all)
{
    all_ = std::move(all);
    const std::set<std::string> only(spec_.only_tiles.begin(), spec_.only_tiles.end());
    for (std::size_t i = 0; i < all_.size(); ++i)
    {
        const BuildingRef& ref = all_[i].ref;
        if (!only.empty() && only.count(ref.owner_tile) == 0)
        {
            continue;
        }
        if (spec_.only_bbox)
        {
            const auto& b = *spec_.only_bbox;
            const double x = ref.reference_point[0];
            const double y = ref.reference_point[1];
            if (!(x >= b[0] && x < b[2] && y >= b[1] && y < b[3]))
            {
                continue;
            }
        }
        listed_index_.push_back(static_cast<std::uint32_t>(i));
        listed_.push_back(ref);
    }
}

Result<BuildingMesh> CityImpl::load_building(std::size_t index) const
{
    if (index >= listed_.size())
    {
        return Status::error(Errc::bad_params, "building index " + std::to_string(index) +
                                                   " out of range (" +
                                                   std::to_string(listed_.size()) + " buildings)");
    }
    const std::uint32_t internal = listed_index_[index];
    try
    {
        return spec_.split == SplitStrategy::components
                   ? load_component_building(all_[internal])
                   : load_footprint_building(all_[internal], static_cast<std::int32_t>(internal));
    }
    catch (const std::bad_alloc&)
    {
        return Status::error(Errc::io_error, "building " + listed_[index].id + ": out of memory");
    }
}

Result<BuildingMesh> CityImpl::load_remainder(std::size_t tile_index) const
{
    if (tile_index >= tiles_.size())
    {
        return Status::error(Errc::bad_params, "tile index " + std::to_string(tile_index) +
                                                   " out of range (" +
                                                   std::to_string(tiles_.size()) + " tiles)");
    }
    try
    {
        return spec_.split == SplitStrategy::components ? load_component_remainder(tile_index)
                                                        : load_footprint_remainder(tile_index);
    }
    catch (const std::bad_alloc&)
    {
        return Status::error(Errc::io_error,
                             "remainder of " + tiles_[tile_index].name + ": out of memory");
    }
}

}  // namespace detail
}  // namespace citylod::tiler

// The core's parameter structs as JSON. Ranges are checked by the core's own validate() functions
// (the single source of truth, also called by the stages); their message names the field, which
// becomes the JSON path of the error.

#include "detail/simplify_codec.h"

#include <cmath>

namespace citylod::config::detail
{
namespace
{

// Turns a core validation failure ("filter: theta_deg must be in (0, 90]" or
// "collapse.max_error_m must be >= 0") into an error at the field's path.
void fail_from_core(const Status& status, const std::string& path, std::string_view stage,
                    const std::vector<std::string>& keys)
{
    std::string detail = status.detail;
    for (const std::string& prefix : {std::string(stage) + ": ", std::string(stage) + "."})
    {
        if (detail.rfind(prefix, 0) == 0)
        {
            detail.erase(0, prefix.size());
            break;
        }
    }
    const std::size_t space = detail.find(' ');
    const std::string field = detail.substr(0, space);
    for (const std::string& key : keys)
    {
        if (key == field && space != std::string::npos)
        {
            fail(child_path(path, key), detail.substr(space + 1));
        }
    }
    fail(path, detail);
}

ObjectCodec<FilterParams> filter_codec()
{
    ObjectCodec<FilterParams> c;
    c.field("iterations", &FilterParams::iterations, integer(),
            "paper 3.1: 10-20 iterations; Fig. 3 converges at 15")
        .field("theta_deg", &FilterParams::theta_deg, number(),
               "eq. (2) and the neighbourhood test, degrees; paper default 20")
        .field("neighbourhood", &FilterParams::neighbourhood,
               enumeration<Neighbourhood>({{Neighbourhood::automatic, "automatic"},
                                           {Neighbourhood::topological, "topological"},
                                           {Neighbourhood::geometric, "geometric"}}),
               "automatic (geometric while the input is crumpled, then topological), "
               "topological (paper) or geometric")
        .field("fix_boundary", &FilterParams::fix_boundary, boolean(),
               "keep border vertices (holes, tile borders) in place")
        .field("stop_displacement_ratio", &FilterParams::stop_displacement_ratio, number(),
               "stop when the largest vertex move falls below this fraction of the mean edge")
        .field("use_alpha", &FilterParams::use_alpha, boolean(),
               "spatial weight alpha of eq. (2) (false: ablation of Fig. 3)")
        .field("use_beta", &FilterParams::use_beta, boolean(),
               "normal proximity weight beta of eq. (2) (false: ablation of Fig. 3)")
        .field("sigma_dist_m", &FilterParams::sigma_dist_m, number(),
               "sigma_dist of eq. (2) in metres; 0 = the mean edge length (paper 3.1)")
        .field("geometric_radius_ratio", &FilterParams::geometric_radius_ratio, number(),
               "geometric neighbourhood radius, in mean edge lengths")
        .field("crumpled_dispersion_deg", &FilterParams::crumpled_dispersion_deg, number(),
               "automatic mode: normal dispersion above which the input counts as crumpled")
        .field("max_geometric_iterations", &FilterParams::max_geometric_iterations, integer(),
               "automatic mode: at most this many geometric iterations")
        .field("crumpled_use_beta", &FilterParams::crumpled_use_beta, boolean(),
               "automatic mode: keep beta in the geometric iterations")
        .field("normal_passes", &FilterParams::normal_passes, integer(),
               "bilateral normal filterings per iteration (paper: 1)")
        .field("vertex_sweeps", &FilterParams::vertex_sweeps, integer(),
               "vertex-update sweeps per normal filtering (paper: 1)");
    const std::vector<std::string> keys = c.keys();
    c.validate(
        [keys](const FilterParams& params, const std::string& path)
        {
            if (Status status = validate(params); !status)
            {
                fail_from_core(status, path, "filter", keys);
            }
        });
    return c;
}

ObjectCodec<SegmentParams> segment_codec()
{
    ObjectCodec<SegmentParams> c;
    c.field("angle_tolerance_deg", &SegmentParams::angle_tolerance_deg, number(),
            "region growing tolerance, degrees (paper section 4: 15)")
        .field("min_region_area_m2", &SegmentParams::min_region_area_m2, number(),
               "smaller regions are reassigned or ungrouped (eq. 6); 0 = automatic, 2 s^2")
        .field("min_region_width_m", &SegmentParams::min_region_width_m, number(),
               "narrower regions count as small; 0 = automatic, 1 s")
        .field("fit_threshold_m", &SegmentParams::fit_threshold_m, number(),
               "mean vertex-plane distance allowed for a reassignment; 0 = automatic, 0.5 s")
        .field("merge_angle_deg", &SegmentParams::merge_angle_deg, number(),
               "coplanar merging: planes within this angle; 0 = automatic, 10 deg")
        .field("merge_offset_m", &SegmentParams::merge_offset_m, number(),
               "coplanar merging: RMS distance to the merged plane; 0 = automatic, 0.25 s")
        .field("merge_coplanar", &SegmentParams::merge_coplanar, boolean(),
               "run the coplanar merging step (paper 3.2)")
        .field("project_contours", &SegmentParams::project_contours, boolean(),
               "move contour vertices onto plane intersections (paper 3.2)")
        .field("projection_min_angle_deg", &SegmentParams::projection_min_angle_deg, number(),
               "planes closer than this angle count as parallel")
        .field("max_projection_m", &SegmentParams::max_projection_m, number(),
               "a contour vertex moving further stays in place; 0 = automatic, 3 e")
        .field("seed_order", &SegmentParams::seed_order,
               enumeration<SeedOrder>(
                   {{SeedOrder::flatness, "flatness"}, {SeedOrder::face_index, "face_index"}}),
               "region growing seeds: flatness (flattest first) or face_index (Algorithm 1)")
        .field("regularize", &SegmentParams::regularize, boolean(),
               "snap noisy planes to vertical, horizontal and the main azimuth (ours)")
        .field("regularize_sigmas", &SegmentParams::regularize_sigmas, number(),
               "snap only within this many standard errors of the plane's normal")
        .field("regularize_max_deg", &SegmentParams::regularize_max_deg, number(),
               "never snap a normal further than this, degrees")
        .field("position_noise_m", &SegmentParams::position_noise_m, number(),
               "input position noise for the snap test; 0 = from the filter, else each region's "
               "RMS");
    const std::vector<std::string> keys = c.keys();
    c.validate(
        [keys](const SegmentParams& params, const std::string& path)
        {
            if (Status status = validate(params); !status)
            {
                fail_from_core(status, path, "segment", keys);
            }
        });
    return c;
}

ObjectCodec<CollapseParams> collapse_codec()
{
    ObjectCodec<CollapseParams> c;
    c.field("target_vertices", &CollapseParams::target_vertices, count(),
            "vertex target; 0 = the LOD chain (or the paper's 2 x planes)")
        .field("target_faces", &CollapseParams::target_faces, count(), "face target; 0 = off")
        .field("target_ratio", &CollapseParams::target_ratio, number(),
               "fraction of the input vertices to keep, in (0,1]; 0 = off")
        .field("max_error_m", &CollapseParams::max_error_m, number(),
               "refuse collapses whose RMS quadric distance exceeds this; 0 = off")
        .field("metric", &CollapseParams::metric,
               enumeration<QuadricMetric>({{QuadricMetric::hierarchical, "hierarchical"},
                                           {QuadricMetric::garland_heckbert, "gh"}}),
               "hierarchical (paper eq. 10) or gh (Garland-Heckbert, eq. 8)")
        .field("min_auto_vertices", &CollapseParams::min_auto_vertices, count(),
               "floor of the automatic target (a closed box needs 8)")
        .field("max_normal_change_deg", &CollapseParams::max_normal_change_deg, number(),
               "refuse collapses turning a face normal by more than this")
        .field("min_triangle_quality", &CollapseParams::min_triangle_quality, number(),
               "refuse collapses creating triangles of lower quality (1 = equilateral)")
        .field("region_tolerance_ratio", &CollapseParams::region_tolerance_ratio, number(),
               "placements stay this many mean edges from every region plane involved")
        .field("boundary_weight", &CollapseParams::boundary_weight, number(),
               "weight of the border quadrics (Garland & Heckbert 1997, 6.2)")
        .field("lock_boundary", &CollapseParams::lock_boundary, boolean(),
               "border vertices never move and are never removed")
        .field("snap_to_planes", &CollapseParams::snap_to_planes, boolean(),
               "after the collapse, put vertices exactly on their plane, line or corner")
        .field("remove_turned_faces", &CollapseParams::remove_turned_faces, boolean(),
               "a last step removes faces turned over against their region's plane")
        .field("max_region_lean_deg", &CollapseParams::max_region_lean_deg, number(),
               "a grouped face leaning more than this off its plane is turned, in (0,180]")
        .field("chunk_faces", &CollapseParams::chunk_faces, count(),
               "meshes of at least 4 x this many faces collapse in chunks first, in parallel; "
               "0 = never")
        .field("chunk_max_error_ratio", &CollapseParams::chunk_max_error_ratio, number(),
               "largest quadric error of a collapse inside a chunk, in mean edges");
    const std::vector<std::string> keys = c.keys();
    c.validate(
        [keys](const CollapseParams& params, const std::string& path)
        {
            if (Status status = validate(params); !status)
            {
                fail_from_core(status, path, "collapse", keys);
            }
        });
    return c;
}

const char* const kLodKinds = "ratio, vertices, auto";

LodTarget read_lod(const Json& value, const std::string& path)
{
    if (!value.is_object())
    {
        fail(path, std::string("expected an object with one of ") + kLodKinds + ", got " +
                       type_name(value));
    }
    std::optional<LodTarget> target;
    for (const auto& [key, item] : value.items())
    {
        if (is_comment_key(key))
        {
            continue;
        }
        const std::string item_path = child_path(path, key);
        if (key != "ratio" && key != "vertices" && key != "auto")
        {
            fail(item_path, "unknown key" + suggestion(key, {"ratio", "vertices", "auto"}));
        }
        if (target)
        {
            fail(path, std::string("give exactly one of ") + kLodKinds);
        }
        if (key == "ratio")
        {
            const double ratio = number([](const double& v)
                                        { return v > 0.0 && v <= 1.0 ? "" : "must be in (0,1]"; })
                                     .read(item, item_path);
            target = LodTarget{LodTarget::Kind::ratio, ratio};
        }
        else if (key == "vertices")
        {
            const std::size_t vertices =
                count([](const std::size_t& v) { return v >= 1 ? "" : "must be >= 1"; })
                    .read(item, item_path);
            target = LodTarget{LodTarget::Kind::vertices, static_cast<double>(vertices)};
        }
        else
        {
            if (!boolean().read(item, item_path))
            {
                fail(item_path, "must be true (leave the LOD out instead)");
            }
            target = LodTarget{LodTarget::Kind::automatic, 0.0};
        }
    }
    if (!target)
    {
        fail(path, std::string("expected one of ") + kLodKinds);
    }
    return *target;
}

}  // namespace

ObjectCodec<SimplifyParams> simplify_codec()
{
    ObjectCodec<SimplifyParams> c;
    c.field("run_filter", &SimplifyParams::run_filter, boolean(),
            "filter first (paper); false is the --no-filter ablation")
        .field("filter", &SimplifyParams::filter, filter_codec().codec(),
               "stage 1, bilateral normal filtering (paper 3.1, docs/filter.md)")
        .field("segment", &SimplifyParams::segment, segment_codec().codec(),
               "stage 2, planar regions (paper 3.2, docs/segment.md); s = min(mean edge, "
               "bbox diagonal / 30)")
        .field("collapse", &SimplifyParams::collapse, collapse_codec().codec(),
               "stage 3, feature-preserving edge collapse (paper 3.3, docs/collapse.md)");
    return c;
}

Codec<std::vector<LodTarget>> lods_codec()
{
    Codec<std::vector<LodTarget>> codec;
    codec.read = [](const Json& value, const std::string& path)
    {
        std::vector<LodTarget> lods;
        if (value.is_string())
        {
            std::string error;
            if (!parse_lod_targets(value.get<std::string>(), lods, error))
            {
                fail(path, error);
            }
            return lods;
        }
        if (!value.is_array())
        {
            fail(path, "expected an array of LODs or a string like \"0.5,0.1,auto\", got " +
                           type_name(value));
        }
        if (value.empty())
        {
            fail(path, "must list at least one LOD");
        }
        for (std::size_t i = 0; i < value.size(); ++i)
        {
            lods.push_back(read_lod(value[i], child_path(path, i)));
        }
        return lods;
    };
    codec.write = [](const std::vector<LodTarget>& lods, bool)
    {
        OrderedJson array = OrderedJson::array();
        for (const LodTarget& lod : lods)
        {
            switch (lod.kind)
            {
                case LodTarget::Kind::ratio:
                    array.push_back({{"ratio", lod.value}});
                    break;
                case LodTarget::Kind::vertices:
                    array.push_back({{"vertices", static_cast<std::size_t>(lod.value)}});
                    break;
                case LodTarget::Kind::automatic:
                    array.push_back({{"auto", true}});
                    break;
            }
        }
        return array;
    };
    return codec;
}

}  // namespace citylod::config::detail

// build_mesh: polygon soup -> cleaned OpenMesh triangle mesh. The steps (weld, face clean-up,
// topology repair) live in their own files; this one checks the soup, chooses the origin and
// assembles the OpenMesh mesh.

#include "detail/io_build.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "detail/io_guard.h"
#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod
{
namespace detail
{
namespace
{

// Coordinates beyond this are no survey in metres or millimetres (the Earth is 1.3e7 m across) and
// would overflow the squares and products of the later stages (face normals, quadrics, moments)
// into inf/NaN. Chosen by us: 1e15 keeps those below 1e70, far from the double range.
constexpr double kMaxCoordinate = 1e15;

Status check_soup(const PolygonSoup& soup, std::string_view name, std::vector<std::uint8_t>& used)
{
    if (soup.offsets.empty() || soup.offsets.front() != 0 ||
        soup.offsets.back() != soup.indices.size())
    {
        return Status::error(Errc::parse_error,
                             in_file(name, "polygon soup offsets do not match its indices"));
    }
    if (soup.points.size() > kMaxSoupVertices)
    {
        return Status::error(Errc::parse_error,
                             in_file(name, "more vertices than 32-bit indices can address"));
    }
    for (std::size_t i = 0; i < soup.points.size(); ++i)
    {
        const Vec3d& p = soup.points[i];
        if (!all_finite(p[0], p[1], p[2]))
        {
            return Status::error(
                Errc::invalid_geometry,
                in_file(name, "vertex " + std::to_string(i) + ": coordinate is NaN or infinite"));
        }
        const double largest = std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
        if (largest > kMaxCoordinate)
        {
            char shown[32];
            std::snprintf(shown, sizeof shown, "%g", largest);
            return Status::error(Errc::invalid_geometry,
                                 in_file(name, "vertex " + std::to_string(i) + ": coordinate " +
                                                   shown + " is beyond 1e15 in magnitude"));
        }
    }
    used.assign(soup.points.size(), 0);
    for (std::size_t f = 0; f < soup.face_count(); ++f)
    {
        const std::uint32_t begin = soup.offsets[f];
        const std::uint32_t end = soup.offsets[f + 1];
        if (end < begin + 3)
        {
            return Status::error(Errc::parse_error,
                                 in_file(name, "face " + std::to_string(f) + " has " +
                                                   std::to_string(end < begin ? 0U : end - begin) +
                                                   " vertices (need at least 3)"));
        }
        for (std::uint32_t i = begin; i < end; ++i)
        {
            if (soup.indices[i] >= soup.points.size())
            {
                return Status::error(
                    Errc::parse_error,
                    in_file(name, "face " + std::to_string(f) + ": vertex index " +
                                      std::to_string(soup.indices[i]) + " out of range (" +
                                      std::to_string(soup.points.size()) + " vertices)"));
            }
            used[soup.indices[i]] = 1;
        }
    }
    return Status::success();
}

// The bbox centre of the used points, rounded to the metre per axis: a round origin is easy to
// read in outputs, and subtracting it is exact for coordinates within a factor 2 of it.
Vec3d choose_origin(const PolygonSoup& soup, std::span<const std::uint8_t> used)
{
    Vec3d lo(0.0, 0.0, 0.0);
    Vec3d hi(0.0, 0.0, 0.0);
    bool first = true;
    for (std::size_t i = 0; i < soup.points.size(); ++i)
    {
        if (used[i] == 0)
        {
            continue;
        }
        if (first)
        {
            lo = hi = soup.points[i];
            first = false;
        }
        lo.minimize(soup.points[i]);
        hi.maximize(soup.points[i]);
    }
    const Vec3d centre = (lo + hi) * 0.5;
    // Adding 0.0 turns -0.0 into 0.0, so the origin prints and hashes the same either side of zero.
    return Vec3d(std::round(centre[0]) + 0.0, std::round(centre[1]) + 0.0,
                 std::round(centre[2]) + 0.0);
}

}  // namespace

Status clean_and_repair(const PolygonSoup& soup, std::string_view name, const ReadOptions& options,
                        LoadReport& report, CleanedTopology& out)
{
    Status status = validate(options);
    if (!status)
    {
        return status;
    }
    report.input_vertices = soup.points.size();
    report.input_faces = soup.face_count();
    std::vector<std::uint8_t> used;
    status = check_soup(soup, name, used);
    if (!status)
    {
        return status;
    }
    if (soup.face_count() == 0)
    {
        return Status::error(
            Errc::empty_mesh,
            in_file(name, "no faces (" + std::to_string(soup.points.size()) + " vertices)"));
    }

    const Vec3d origin = options.recentre ? choose_origin(soup, used) : Vec3d(0.0, 0.0, 0.0);
    const LocalPoints local{soup.points, origin};
    // Exact welding on the world coordinates, as written in the file; near welding in the local
    // frame, where the tolerance is not lost in the magnitude of the coordinates.
    std::vector<std::uint32_t> remap = weld_exact(soup.points, report.welded_vertices);
    if (options.weld_tolerance_m > 0.0)
    {
        weld_near(local, options.weld_tolerance_m, remap, report.welded_vertices);
    }

    const std::vector<Triangle> triangles = clean_faces(soup, remap, local, report);
    if (triangles.empty())
    {
        return Status::error(
            Errc::empty_mesh,
            in_file(name, "no faces left after dropping " +
                              std::to_string(report.degenerate_faces) + " degenerate and " +
                              std::to_string(report.duplicate_faces) + " duplicate faces"));
    }
    std::vector<std::uint8_t> referenced(soup.points.size(), 0);
    for (const Triangle& t : triangles)
    {
        referenced[t[0]] = referenced[t[1]] = referenced[t[2]] = 1;
    }
    for (std::size_t i = 0; i < soup.points.size(); ++i)
    {
        report.unreferenced_vertices += remap[i] == i && referenced[i] == 0 ? 1U : 0U;
    }

    out.origin = origin;
    out.topology = repair_topology(triangles, soup.points.size(), report);
    return Status::success();
}

Status build_cleaned_mesh(const PolygonSoup& soup, std::string_view name,
                          const ReadOptions& options, LoadedMesh& out)
{
    CleanedTopology cleaned;
    Status status = clean_and_repair(soup, name, options, out.report, cleaned);
    if (!status)
    {
        return status;
    }
    assemble_mesh(cleaned.topology, LocalPoints{soup.points, cleaned.origin}, out.mesh, out.report);
    set_mesh_origin(out.mesh, cleaned.origin);
    return Status::success();
}

}  // namespace detail

Status validate(const ReadOptions& options)
{
    if (!std::isfinite(options.weld_tolerance_m) || options.weld_tolerance_m < 0.0)
    {
        return Status::error(Errc::bad_params, "weld_tolerance_m must be finite and >= 0, got " +
                                                   std::to_string(options.weld_tolerance_m));
    }
    return Status::success();
}

Result<LoadedMesh> build_mesh(const PolygonSoup& soup, std::string_view name,
                              const ReadOptions& options)
{
    return detail::fill_in_place(
        [&](LoadedMesh& out)
        {
            return detail::guarded(
                name, [&] { return detail::build_cleaned_mesh(soup, name, options, out); });
        });
}

}  // namespace citylod

#include "city_fixture.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "citylod/core/polygon.h"
#include "citylod/tiler/components.h"

#include "../../../tiler/src/detail/overlay.h"

namespace citylod::tiler::testing
{
namespace
{

namespace fs = std::filesystem;

Tri oriented(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    return Tri{a, b, c};
}

bool lex_less(const Vec3d& a, const Vec3d& b)
{
    return a[0] < b[0] || (a[0] == b[0] && (a[1] < b[1] || (a[1] == b[1] && a[2] < b[2])));
}

// Splits a convex polygon by the plane p[axis] = value; cut points are computed from the edge's
// endpoints in lexicographic order and snapped onto the plane, so both sides agree bit for bit.
void split(const std::vector<Vec3d>& polygon, int axis, double value, std::vector<Vec3d>& below,
           std::vector<Vec3d>& above)
{
    below.clear();
    above.clear();
    const std::size_t n = polygon.size();
    for (std::size_t i = 0; i < n; ++i)
    {
        const Vec3d& p = polygon[i];
        const Vec3d& q = polygon[(i + 1) % n];
        const double dp = p[axis] - value;
        const double dq = q[axis] - value;
        if (dp <= 0.0)
        {
            below.push_back(p);
        }
        if (dp >= 0.0)
        {
            above.push_back(p);
        }
        if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0))
        {
            const Vec3d& a = lex_less(p, q) ? p : q;
            const Vec3d& b = lex_less(p, q) ? q : p;
            const double t = (value - a[axis]) / (b[axis] - a[axis]);
            Vec3d x = a + t * (b - a);
            x[axis] = value;
            below.push_back(x);
            above.push_back(x);
        }
    }
}

std::string tile_name(long i, long j)
{
    char name[64];
    std::snprintf(name, sizeof(name), "Tile_%c%03ld_%c%03ld", i < 0 ? '-' : '+', std::labs(i),
                  j < 0 ? '-' : '+', std::labs(j));
    return name;
}

double jitter(std::uint64_t seed, const Vec3d& p, long i, long j, int k)
{
    std::uint64_t h = seed * 0x9E3779B97F4A7C15ULL;
    for (int axis = 0; axis < 3; ++axis)
    {
        h ^= std::bit_cast<std::uint64_t>(p[axis]) + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    }
    h ^= static_cast<std::uint64_t>(i * 73856093L) ^ static_cast<std::uint64_t>(j * 19349663L) ^
         static_cast<std::uint64_t>(k * 83492791L);
    std::mt19937_64 rng(h);
    return std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
}

}  // namespace

void add_grid(TriList& out, const Vec3d& corner, const Vec3d& u, const Vec3d& v, int nu, int nv)
{
    const auto at = [&](int i, int j)
    {
        return corner + (u * static_cast<double>(i)) / static_cast<double>(nu) +
               (v * static_cast<double>(j)) / static_cast<double>(nv);
    };
    for (int j = 0; j < nv; ++j)
    {
        for (int i = 0; i < nu; ++i)
        {
            out.push_back(oriented(at(i, j), at(i + 1, j), at(i + 1, j + 1)));
            out.push_back(oriented(at(i, j), at(i + 1, j + 1), at(i, j + 1)));
        }
    }
}

void add_prism_building(TriList& out, const Polygon2& footprint, double base_z, double height,
                        double edge)
{
    const std::size_t n = footprint.size();
    const int nz = std::max(1, static_cast<int>(std::ceil(height / edge)));
    for (std::size_t k = 0; k < n; ++k)
    {
        const auto& p = footprint[k];
        const auto& q = footprint[(k + 1) % n];
        const double length = std::hypot(q[0] - p[0], q[1] - p[1]);
        const int nu = std::max(1, static_cast<int>(std::ceil(length / edge)));
        add_grid(out, Vec3d(p[0], p[1], base_z), Vec3d(q[0] - p[0], q[1] - p[1], 0.0),
                 Vec3d(0.0, 0.0, height), nu, nz);
    }
    const bool axis_rectangle =
        n == 4 && footprint[0][1] == footprint[1][1] && footprint[1][0] == footprint[2][0] &&
        footprint[2][1] == footprint[3][1] && footprint[3][0] == footprint[0][0];
    if (axis_rectangle)
    {
        const double w = footprint[1][0] - footprint[0][0];
        const double d = footprint[3][1] - footprint[0][1];
        add_grid(out, Vec3d(footprint[0][0], footprint[0][1], base_z + height), Vec3d(w, 0, 0),
                 Vec3d(0, d, 0), std::max(1, static_cast<int>(std::ceil(w / edge))),
                 std::max(1, static_cast<int>(std::ceil(d / edge))));
        return;
    }
    std::vector<Vec3d> loop;
    for (const auto& p : footprint)
    {
        loop.emplace_back(p[0], p[1], base_z + height);
    }
    for (const auto& t : triangulate_polygon(loop))
    {
        out.push_back(oriented(loop[t[0]], loop[t[1]], loop[t[2]]));
    }
}

void add_gable_building(TriList& out, double x0, double y0, double x1, double y1, double height,
                        double ridge, double edge)
{
    const double w = x1 - x0;
    const double d = y1 - y0;
    const int nx = std::max(1, static_cast<int>(std::lround(w / edge)));
    const int ny = std::max(1, static_cast<int>(std::lround(d / edge)));
    const int nz = std::max(1, static_cast<int>(std::lround(height / edge)));
    // Long walls (south, north) and the lower part of the gable walls (west, east).
    add_grid(out, Vec3d(x0, y0, 0), Vec3d(w, 0, 0), Vec3d(0, 0, height), nx, nz);
    add_grid(out, Vec3d(x1, y1, 0), Vec3d(-w, 0, 0), Vec3d(0, 0, height), nx, nz);
    add_grid(out, Vec3d(x1, y0, 0), Vec3d(0, d, 0), Vec3d(0, 0, height), ny, nz);
    add_grid(out, Vec3d(x0, y1, 0), Vec3d(0, -d, 0), Vec3d(0, 0, height), ny, nz);
    // Gable triangles and the two roof slopes, ridge along x at y = (y0 + y1) / 2.
    const double ym = 0.5 * (y0 + y1);
    const double zr = height + ridge;
    out.push_back(oriented(Vec3d(x1, y0, height), Vec3d(x1, y1, height), Vec3d(x1, ym, zr)));
    out.push_back(oriented(Vec3d(x0, y1, height), Vec3d(x0, y0, height), Vec3d(x0, ym, zr)));
    add_grid(out, Vec3d(x0, y0, height), Vec3d(w, 0, 0), Vec3d(0, ym - y0, ridge), nx, 1);
    add_grid(out, Vec3d(x1, y1, height), Vec3d(-w, 0, 0), Vec3d(0, ym - y1, ridge), nx, 1);
}

Polygon2 rectangle(double x0, double y0, double x1, double y1)
{
    return Polygon2{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Polygon2 rotated_rectangle(double cx, double cy, double w, double d, double angle_deg)
{
    const double a = angle_deg * std::numbers::pi / 180.0;
    const double c = std::cos(a);
    const double s = std::sin(a);
    Polygon2 out;
    for (const auto& [x, y] : std::vector<std::array<double, 2>>{
             {-w / 2, -d / 2}, {w / 2, -d / 2}, {w / 2, d / 2}, {-w / 2, d / 2}})
    {
        out.push_back({cx + c * x - s * y, cy + s * x + c * y});
    }
    return out;
}

void write_text(const fs::path& file, const std::string& text)
{
    fs::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary);
    out << text;
    if (!out)
    {
        throw std::runtime_error("cannot write " + file.string());
    }
}

namespace
{

void write_obj_tris(const std::vector<Tri>& tris, const fs::path& file,
                    const std::function<Vec3d(const Vec3d&)>& move)
{
    std::map<std::array<std::uint64_t, 3>, std::size_t> index;
    std::ostringstream v;
    std::ostringstream f;
    char line[256];
    for (const Tri& t : tris)
    {
        std::array<std::size_t, 3> ids{};
        for (std::size_t k = 0; k < 3; ++k)
        {
            const Vec3d& p = t[k];
            const std::array<std::uint64_t, 3> key{std::bit_cast<std::uint64_t>(p[0] + 0.0),
                                                   std::bit_cast<std::uint64_t>(p[1] + 0.0),
                                                   std::bit_cast<std::uint64_t>(p[2] + 0.0)};
            auto [it, inserted] = index.try_emplace(key, index.size() + 1);
            if (inserted)
            {
                const Vec3d q = move(p);
                std::snprintf(line, sizeof(line), "v %.17g %.17g %.17g\n", q[0], q[1], q[2]);
                v << line;
            }
            ids[k] = it->second;
        }
        f << "f " << ids[0] << ' ' << ids[1] << ' ' << ids[2] << '\n';
    }
    write_text(file, v.str() + f.str());
}

}  // namespace

void write_obj(const TriList& soup, const fs::path& file)
{
    write_obj_tris(soup, file, [](const Vec3d& p) { return p; });
}

std::vector<std::string> write_tiles(const TriList& soup, const fs::path& dir,
                                     const TilingSpec& spec)
{
    const double s = spec.tile_size_m;
    const auto ox = spec.grid_offset_m[0];
    const auto oy = spec.grid_offset_m[1];
    std::map<std::pair<long, long>, std::vector<Tri>> tiles;
    std::vector<Vec3d> below;
    std::vector<Vec3d> above;
    std::vector<std::array<Vec3d, 3>> pieces;
    for (const Tri& t : soup)
    {
        std::vector<std::vector<Vec3d>> columns;
        std::vector<Vec3d> rest{t[0], t[1], t[2]};
        const double xmin = std::min({t[0][0], t[1][0], t[2][0]});
        const double xmax = std::max({t[0][0], t[1][0], t[2][0]});
        for (long k = static_cast<long>(std::floor((xmin - ox) / s)) + 1;
             ox + static_cast<double>(k) * s < xmax; ++k)
        {
            split(rest, 0, ox + static_cast<double>(k) * s, below, above);
            if (below.size() >= 3)
            {
                columns.push_back(below);
            }
            rest = above;
        }
        if (rest.size() >= 3)
        {
            columns.push_back(rest);
        }
        for (std::vector<Vec3d>& column : columns)
        {
            double ymin = column[0][1];
            double ymax = column[0][1];
            for (const Vec3d& p : column)
            {
                ymin = std::min(ymin, p[1]);
                ymax = std::max(ymax, p[1]);
            }
            std::vector<std::vector<Vec3d>> cells;
            std::vector<Vec3d> part = column;
            for (long k = static_cast<long>(std::floor((ymin - oy) / s)) + 1;
                 oy + static_cast<double>(k) * s < ymax; ++k)
            {
                split(part, 1, oy + static_cast<double>(k) * s, below, above);
                if (below.size() >= 3)
                {
                    cells.push_back(below);
                }
                part = above;
            }
            if (part.size() >= 3)
            {
                cells.push_back(part);
            }
            for (const std::vector<Vec3d>& cell : cells)
            {
                Vec3d centre(0, 0, 0);
                for (const Vec3d& p : cell)
                {
                    centre += p;
                }
                centre /= static_cast<double>(cell.size());
                const long i = static_cast<long>(std::floor((centre[0] - ox) / s));
                const long j = static_cast<long>(std::floor((centre[1] - oy) / s));
                pieces.clear();
                detail::triangulate_piece(cell, pieces);
                for (const auto& piece : pieces)
                {
                    if (!detail::zero_area_triangle(piece[0], piece[1], piece[2]))
                    {
                        tiles[{i, j}].push_back(Tri{piece[0], piece[1], piece[2]});
                    }
                }
            }
        }
    }
    std::vector<std::string> names;
    for (const auto& [ij, tris] : tiles)
    {
        // Plain variables, not a structured binding: clang 14 cannot capture bindings in a lambda.
        const long i = ij.first;
        const long j = ij.second;
        const std::string name = tile_name(i, j);
        names.push_back(name);
        const fs::path folder = (spec.data_folder ? dir / "Data" : dir) / name;
        const double bx0 = ox + static_cast<double>(i) * s;
        const double bx1 = bx0 + s;
        const double by0 = oy + static_cast<double>(j) * s;
        const double by1 = by0 + s;
        write_obj_tris(tris, folder / (name + ".obj"),
                       [&](const Vec3d& p)
                       {
                           if (spec.border_jitter_m <= 0.0)
                           {
                               return p;
                           }
                           Vec3d q = p;
                           const bool on_x = p[0] == bx0 || p[0] == bx1;
                           const bool on_y = p[1] == by0 || p[1] == by1;
                           if (on_x || on_y)
                           {
                               const double r = spec.border_jitter_m;
                               if (!on_x)
                               {
                                   q[0] += r * jitter(spec.seed, p, i, j, 0);
                               }
                               if (!on_y)
                               {
                                   q[1] += r * jitter(spec.seed, p, i, j, 1);
                               }
                               q[2] += r * jitter(spec.seed, p, i, j, 2);
                           }
                           return q;
                       });
    }
    return names;
}

void write_metadata(const fs::path& dir, const std::string& srs,
                    const std::array<double, 3>* origin)
{
    std::ostringstream xml;
    xml << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<ModelMetadata version=\"1\">\n"
        << "\t<!--Spatial Reference System-->\n\t<SRS>" << srs << "</SRS>\n";
    if (origin != nullptr)
    {
        char text[200];
        std::snprintf(text, sizeof(text), "%.17g,%.17g,%.17g", (*origin)[0], (*origin)[1],
                      (*origin)[2]);
        xml << "\t<!--Origin in Spatial Reference System-->\n\t<SRSOrigin>" << text
            << "</SRSOrigin>\n";
    }
    xml << "\t<Texture>\n\t\t<ColorSource>Visible</ColorSource>\n\t</Texture>\n</ModelMetadata>\n";
    write_text(dir / "metadata.xml", xml.str());
}

void write_geojson(const fs::path& file, const std::vector<FootprintFeature>& features,
                   const std::string& crs_urn, const std::array<double, 2>& offset)
{
    std::ostringstream json;
    json << "{\"type\": \"FeatureCollection\",";
    if (!crs_urn.empty())
    {
        json << "\"crs\": {\"type\": \"name\", \"properties\": {\"name\": \"" << crs_urn << "\"}},";
    }
    json << "\"features\": [";
    char number[64];
    const auto ring = [&](const Polygon2& polygon)
    {
        json << '[';
        for (std::size_t k = 0; k <= polygon.size(); ++k)
        {
            const auto& p = polygon[k % polygon.size()];
            std::snprintf(number, sizeof(number), "[%.17g, %.17g]", p[0] + offset[0],
                          p[1] + offset[1]);
            json << (k == 0 ? "" : ", ") << number;
        }
        json << ']';
    };
    for (std::size_t f = 0; f < features.size(); ++f)
    {
        json << (f == 0 ? "" : ",") << "{\"type\": \"Feature\", \"properties\": {\"id\": \""
             << features[f].id << "\", \"name\": \"" << features[f].name
             << "\"}, \"geometry\": {\"type\": \"Polygon\", \"coordinates\": [";
        ring(features[f].outer);
        for (const Polygon2& hole : features[f].holes)
        {
            json << ", ";
            ring(hole);
        }
        json << "]}}";
    }
    json << "]}\n";
    write_text(file, json.str());
}

SurfaceMeasure measure(const TriList& soup)
{
    SurfaceMeasure m;
    for (const Tri& t : soup)
    {
        const double a = 0.5 * OpenMesh::cross(t[1] - t[0], t[2] - t[0]).norm();
        m.area += a;
        m.centroid += a * (t[0] + t[1] + t[2]) / 3.0;
    }
    if (m.area > 0.0)
    {
        m.centroid /= m.area;
    }
    return m;
}

SurfaceMeasure measure(const Mesh& mesh)
{
    TriList soup;
    const Vec3d origin = mesh_origin(mesh);
    for (auto f : mesh.faces())
    {
        Tri t;
        std::size_t k = 0;
        for (auto v : mesh.fv_range(f))
        {
            t[k++] = mesh.point(v) + origin;
        }
        soup.push_back(t);
    }
    return measure(soup);
}

double soup_area(const TriList& soup)
{
    return measure(soup).area;
}

int component_count(const Mesh& mesh)
{
    int count = 0;
    (void)face_components(mesh, count);
    return count;
}

bool inside_or_on(const Polygon2& polygon, double x, double y, double tolerance)
{
    bool inside = false;
    const std::size_t n = polygon.size();
    for (std::size_t k = 0, prev = n - 1; k < n; prev = k++)
    {
        const auto& p = polygon[k];
        const auto& q = polygon[prev];
        const double dx = q[0] - p[0];
        const double dy = q[1] - p[1];
        const double t =
            std::clamp(((x - p[0]) * dx + (y - p[1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
        if (std::hypot(p[0] + t * dx - x, p[1] + t * dy - y) <= tolerance)
        {
            return true;
        }
        if ((p[1] > y) != (q[1] > y) && x < p[0] + (y - p[1]) * dx / dy)
        {
            inside = !inside;
        }
    }
    return inside;
}

ScratchDir::ScratchDir()
{
    std::random_device device;
    path_ = fs::temp_directory_path() /
            ("citylod-tiler-" + std::to_string(device()) + "-" + std::to_string(device()));
    fs::create_directories(path_);
}

ScratchDir::~ScratchDir()
{
    std::error_code ignored;
    fs::remove_all(path_, ignored);
}

void expect_same_city(const City& cached, const City& reread)
{
    ASSERT_EQ(cached.buildings().size(), reread.buildings().size());
    for (std::size_t i = 0; i < cached.buildings().size(); ++i)
    {
        EXPECT_EQ(cached.buildings()[i].bbox, reread.buildings()[i].bbox);
        EXPECT_EQ(cached.buildings()[i].face_estimate, reread.buildings()[i].face_estimate);
        Result<BuildingMesh> a = cached.load_building(i);
        Result<BuildingMesh> b = reread.load_building(i);
        ASSERT_TRUE(a && b);
        ASSERT_EQ(a->mesh.n_vertices(), b->mesh.n_vertices());
        ASSERT_EQ(a->mesh.n_faces(), b->mesh.n_faces());
        EXPECT_EQ(a->locked_vertices, b->locked_vertices);
        for (auto v : a->mesh.vertices())
        {
            EXPECT_EQ(a->mesh.point(v), b->mesh.point(v)) << "building " << i;
        }
    }
    for (std::size_t t = 0; t < cached.tiles().size(); ++t)
    {
        Result<BuildingMesh> a = cached.load_remainder(t);
        Result<BuildingMesh> b = reread.load_remainder(t);
        ASSERT_TRUE(a && b);
        ASSERT_EQ(a->mesh.n_faces(), b->mesh.n_faces());
        ASSERT_EQ(a->mesh.n_vertices(), b->mesh.n_vertices());
        EXPECT_EQ(a->locked_vertices, b->locked_vertices);
        for (auto v : a->mesh.vertices())
        {
            EXPECT_EQ(a->mesh.point(v), b->mesh.point(v)) << "remainder " << t;
        }
    }
}

}  // namespace citylod::tiler::testing

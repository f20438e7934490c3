// The coarse models: each building is a closed (or, for the plane and the block's ground, open) set
// of exact polygons. Dimensions are in metres and loosely follow small European houses.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "citylod/core/polygon.h"

#include "coarse.h"

namespace citylod::synth
{

int PolygonModel::add_plane()
{
    surfaces.push_back(Surface{});
    surface_plane.push_back(plane_count++);
    surface_edge_length.push_back(0.0);
    return static_cast<int>(surfaces.size()) - 1;
}

int PolygonModel::add_curved(const Surface& surface)
{
    surfaces.push_back(surface);
    surface_plane.push_back(-1);
    surface_edge_length.push_back(0.0);
    return static_cast<int>(surfaces.size()) - 1;
}

int PolygonModel::add_unlabelled_plane()
{
    surfaces.push_back(Surface{});
    surface_plane.push_back(-1);
    surface_edge_length.push_back(0.0);
    return static_cast<int>(surfaces.size()) - 1;
}

void PolygonModel::add(std::vector<Vec3d> loop, int surface, const Vec3d& outward_hint, int part)
{
    if (OpenMesh::dot(newell_normal(loop), outward_hint) < 0.0)
    {
        std::reverse(loop.begin(), loop.end());
    }
    polygons.push_back(ModelPolygon{std::move(loop), surface, part});
}

Vec3d project_onto(const Surface& surface, const Vec3d& p)
{
    switch (surface.kind)
    {
        case SurfaceKind::plane:
            return p;
        case SurfaceKind::cylinder:
        {
            Vec3d radial(p[0] - surface.centre[0], p[1] - surface.centre[1], 0.0);
            const double length = radial.norm();
            if (length == 0.0)
            {
                return p;
            }
            radial *= surface.radius / length;
            return Vec3d(surface.centre[0] + radial[0], surface.centre[1] + radial[1], p[2]);
        }
        case SurfaceKind::sphere:
        {
            const Vec3d radial = p - surface.centre;
            const double length = radial.norm();
            return length == 0.0 ? p : surface.centre + radial * (surface.radius / length);
        }
        case SurfaceKind::torus:
        {
            const Vec3d local = p - surface.centre;
            Vec3d ring(local[0], local[1], 0.0);
            const double ring_length = ring.norm();
            if (ring_length == 0.0)
            {
                return p;
            }
            ring *= surface.radius / ring_length;
            const Vec3d tube = local - ring;
            const double tube_length = tube.norm();
            return tube_length == 0.0
                       ? p
                       : surface.centre + ring + tube * (surface.minor_radius / tube_length);
        }
    }
    return p;
}

namespace detail
{
namespace
{

const Vec3d kUp(0, 0, 1);
const Vec3d kDown(0, 0, -1);

// Four walls of an axis-aligned box from z0 to z1.
void add_box_walls(PolygonModel& m, double x0, double y0, double x1, double y1, double z0,
                   double z1)
{
    m.add({{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}}, m.add_plane(), Vec3d(0, -1, 0));
    m.add({{x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}}, m.add_plane(), Vec3d(0, 1, 0));
    m.add({{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}}, m.add_plane(), Vec3d(-1, 0, 0));
    m.add({{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}}, m.add_plane(), Vec3d(1, 0, 0));
}

void add_rectangle_z(PolygonModel& m, double x0, double y0, double x1, double y1, double z,
                     int surface, const Vec3d& hint)
{
    m.add({{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}}, surface, hint);
}

// A flat disk as a triangle fan around its centre, so the densified disk has well-shaped triangles.
void add_disk(PolygonModel& m, const Vec3d& centre, double radius, int segments, int surface,
              const Vec3d& hint)
{
    for (int i = 0; i < segments; ++i)
    {
        const double a0 = 2.0 * std::numbers::pi * i / segments;
        const double a1 = 2.0 * std::numbers::pi * ((i + 1) % segments) / segments;
        m.add({centre, centre + Vec3d(radius * std::cos(a0), radius * std::sin(a0), 0.0),
               centre + Vec3d(radius * std::cos(a1), radius * std::sin(a1), 0.0)},
              surface, hint);
    }
}

}  // namespace

PolygonModel make_plane_patch()
{
    PolygonModel m;
    add_rectangle_z(m, 0, 0, 10, 10, 0, m.add_plane(), kUp);
    return m;
}

PolygonModel make_flat_box()
{
    PolygonModel m;
    add_rectangle_z(m, 0, 0, 10, 8, 0, m.add_plane(), kDown);
    add_rectangle_z(m, 0, 0, 10, 8, 6, m.add_plane(), kUp);
    add_box_walls(m, 0, 0, 10, 8, 0, 6);
    return m;
}

PolygonModel make_gable_house()
{
    PolygonModel m;
    add_rectangle_z(m, 0, 0, 10, 8, 0, m.add_plane(), kDown);
    m.add({{0, 0, 0}, {10, 0, 0}, {10, 0, 5}, {0, 0, 5}}, m.add_plane(), Vec3d(0, -1, 0));
    m.add({{0, 8, 0}, {10, 8, 0}, {10, 8, 5}, {0, 8, 5}}, m.add_plane(), Vec3d(0, 1, 0));
    m.add({{0, 0, 0}, {0, 8, 0}, {0, 8, 5}, {0, 4, 8}, {0, 0, 5}}, m.add_plane(), Vec3d(-1, 0, 0));
    m.add({{10, 0, 0}, {10, 8, 0}, {10, 8, 5}, {10, 4, 8}, {10, 0, 5}}, m.add_plane(),
          Vec3d(1, 0, 0));
    m.add({{0, 0, 5}, {10, 0, 5}, {10, 4, 8}, {0, 4, 8}}, m.add_plane(), Vec3d(0, -1, 1));
    m.add({{0, 8, 5}, {10, 8, 5}, {10, 4, 8}, {0, 4, 8}}, m.add_plane(), Vec3d(0, 1, 1));
    return m;
}

PolygonModel make_hip_house()
{
    PolygonModel m;
    add_rectangle_z(m, 0, 0, 12, 8, 0, m.add_plane(), kDown);
    add_box_walls(m, 0, 0, 12, 8, 0, 5);
    m.add({{0, 0, 5}, {12, 0, 5}, {8, 4, 8}, {4, 4, 8}}, m.add_plane(), Vec3d(0, -1, 1));
    m.add({{0, 8, 5}, {12, 8, 5}, {8, 4, 8}, {4, 4, 8}}, m.add_plane(), Vec3d(0, 1, 1));
    m.add({{0, 0, 5}, {0, 8, 5}, {4, 4, 8}}, m.add_plane(), Vec3d(-1, 0, 1));
    m.add({{12, 0, 5}, {12, 8, 5}, {8, 4, 8}}, m.add_plane(), Vec3d(1, 0, 1));
    return m;
}

PolygonModel make_l_shape()
{
    // Wing A: x 0..10, y 0..6, 8 m high; wing B: x 0..4, y 6..12, 5 m high.
    PolygonModel m;
    m.add({{0, 0, 0}, {10, 0, 0}, {10, 6, 0}, {4, 6, 0}, {4, 12, 0}, {0, 12, 0}}, m.add_plane(),
          kDown);
    add_rectangle_z(m, 0, 0, 10, 6, 8, m.add_plane(), kUp);
    add_rectangle_z(m, 0, 6, 4, 12, 5, m.add_plane(), kUp);
    m.add({{0, 0, 0}, {10, 0, 0}, {10, 0, 8}, {0, 0, 8}}, m.add_plane(), Vec3d(0, -1, 0));
    m.add({{10, 0, 0}, {10, 6, 0}, {10, 6, 8}, {10, 0, 8}}, m.add_plane(), Vec3d(1, 0, 0));
    m.add({{10, 6, 0}, {4, 6, 0}, {4, 6, 5}, {0, 6, 5}, {0, 6, 8}, {10, 6, 8}}, m.add_plane(),
          Vec3d(0, 1, 0));
    m.add({{4, 6, 0}, {4, 12, 0}, {4, 12, 5}, {4, 6, 5}}, m.add_plane(), Vec3d(1, 0, 0));
    m.add({{0, 12, 0}, {4, 12, 0}, {4, 12, 5}, {0, 12, 5}}, m.add_plane(), Vec3d(0, 1, 0));
    m.add({{0, 0, 0}, {0, 12, 0}, {0, 12, 5}, {0, 6, 5}, {0, 6, 8}, {0, 0, 8}}, m.add_plane(),
          Vec3d(-1, 0, 0));
    return m;
}

PolygonModel make_dormer_house()
{
    // The gable house with two flat-roofed dormers on the south slope and a chimney on the north
    // slope. The roof planes are cut into strips around the openings; collinear vertices on the
    // strip borders keep the model conforming.
    PolygonModel m;
    const auto south_z = [](double y) { return 5.0 + 0.75 * y; };
    const auto north_z = [](double y) { return 8.0 - 0.75 * (y - 4.0); };
    add_rectangle_z(m, 0, 0, 10, 8, 0, m.add_plane(), kDown);
    m.add({{0, 0, 0}, {10, 0, 0}, {10, 0, 5}, {0, 0, 5}}, m.add_plane(), Vec3d(0, -1, 0));
    m.add({{0, 8, 0}, {10, 8, 0}, {10, 8, 5}, {0, 8, 5}}, m.add_plane(), Vec3d(0, 1, 0));
    m.add({{0, 0, 0}, {0, 8, 0}, {0, 8, 5}, {0, 4, 8}, {0, 0, 5}}, m.add_plane(), Vec3d(-1, 0, 0));
    m.add({{10, 0, 0}, {10, 8, 0}, {10, 8, 5}, {10, 4, 8}, {10, 0, 5}}, m.add_plane(),
          Vec3d(1, 0, 0));

    // Dormers: x in [1.5, 4] and [6, 8.5], front wall at y = 0.8, flat top at z = 7.4.
    const double yf = 0.8;
    const double zf = south_z(yf);
    const double zt = 7.4;
    const double yb = (zt - 5.0) / 0.75;
    const double dx[2][2] = {{1.5, 4.0}, {6.0, 8.5}};
    const Vec3d south_hint(0, -1, 1);
    const int south_roof = m.add_plane();
    m.add({{0, 0, 5},
           {10, 0, 5},
           {10, yf, zf},
           {8.5, yf, zf},
           {6, yf, zf},
           {4, yf, zf},
           {1.5, yf, zf},
           {0, yf, zf}},
          south_roof, south_hint);
    m.add({{0, yf, zf}, {1.5, yf, zf}, {1.5, yb, zt}, {0, yb, zt}}, south_roof, south_hint);
    m.add({{4, yf, zf}, {6, yf, zf}, {6, yb, zt}, {4, yb, zt}}, south_roof, south_hint);
    m.add({{8.5, yf, zf}, {10, yf, zf}, {10, yb, zt}, {8.5, yb, zt}}, south_roof, south_hint);
    m.add({{0, yb, zt},
           {1.5, yb, zt},
           {4, yb, zt},
           {6, yb, zt},
           {8.5, yb, zt},
           {10, yb, zt},
           {10, 4, 8},
           {0, 4, 8}},
          south_roof, south_hint);
    const int dormer_front = m.add_plane();
    const int dormer_top = m.add_plane();
    for (const auto& d : dx)
    {
        m.add({{d[0], yf, zf}, {d[1], yf, zf}, {d[1], yf, zt}, {d[0], yf, zt}}, dormer_front,
              Vec3d(0, -1, 0));
        m.add({{d[0], yf, zt}, {d[1], yf, zt}, {d[1], yb, zt}, {d[0], yb, zt}}, dormer_top, kUp);
        m.add({{d[0], yf, zf}, {d[0], yf, zt}, {d[0], yb, zt}}, m.add_plane(), Vec3d(-1, 0, 0));
        m.add({{d[1], yf, zf}, {d[1], yf, zt}, {d[1], yb, zt}}, m.add_plane(), Vec3d(1, 0, 0));
    }

    // Chimney: x in [6.4, 7.6], y in [5.4, 6.6], top at z = 9.5.
    const double cx0 = 6.4;
    const double cx1 = 7.6;
    const double cy0 = 5.4;
    const double cy1 = 6.6;
    const double ctop = 9.5;
    const double z0 = north_z(cy0);
    const double z1 = north_z(cy1);
    const Vec3d north_hint(0, 1, 1);
    const int north_roof = m.add_plane();
    m.add({{0, 4, 8}, {10, 4, 8}, {10, cy0, z0}, {cx1, cy0, z0}, {cx0, cy0, z0}, {0, cy0, z0}},
          north_roof, north_hint);
    m.add({{0, cy0, z0}, {cx0, cy0, z0}, {cx0, cy1, z1}, {0, cy1, z1}}, north_roof, north_hint);
    m.add({{cx1, cy0, z0}, {10, cy0, z0}, {10, cy1, z1}, {cx1, cy1, z1}}, north_roof, north_hint);
    m.add({{0, cy1, z1}, {cx0, cy1, z1}, {cx1, cy1, z1}, {10, cy1, z1}, {10, 8, 5}, {0, 8, 5}},
          north_roof, north_hint);
    m.add({{cx0, cy0, z0}, {cx0, cy1, z1}, {cx0, cy1, ctop}, {cx0, cy0, ctop}}, m.add_plane(),
          Vec3d(-1, 0, 0));
    m.add({{cx1, cy0, z0}, {cx1, cy1, z1}, {cx1, cy1, ctop}, {cx1, cy0, ctop}}, m.add_plane(),
          Vec3d(1, 0, 0));
    m.add({{cx0, cy0, z0}, {cx1, cy0, z0}, {cx1, cy0, ctop}, {cx0, cy0, ctop}}, m.add_plane(),
          Vec3d(0, -1, 0));
    m.add({{cx0, cy1, z1}, {cx1, cy1, z1}, {cx1, cy1, ctop}, {cx0, cy1, ctop}}, m.add_plane(),
          Vec3d(0, 1, 0));
    add_rectangle_z(m, cx0, cy0, cx1, cy1, ctop, m.add_plane(), kUp);
    return m;
}

PolygonModel make_tower()
{
    PolygonModel m;
    const int segments = 24;
    const double radius = 4.0;
    const double height = 15.0;
    const int side = m.add_curved(Surface{SurfaceKind::cylinder, Vec3d(0, 0, 0), radius, 0.0});
    add_disk(m, Vec3d(0, 0, 0), radius, segments, m.add_plane(), kDown);
    add_disk(m, Vec3d(0, 0, height), radius, segments, m.add_plane(), kUp);
    for (int i = 0; i < segments; ++i)
    {
        const double a0 = 2.0 * std::numbers::pi * i / segments;
        const double a1 = 2.0 * std::numbers::pi * ((i + 1) % segments) / segments;
        const Vec3d p0(radius * std::cos(a0), radius * std::sin(a0), 0.0);
        const Vec3d p1(radius * std::cos(a1), radius * std::sin(a1), 0.0);
        const Vec3d up(0, 0, height);
        m.add({p0, p1, p1 + up, p0 + up}, side, (p0 + p1) * 0.5);
    }
    return m;
}

PolygonModel make_dome()
{
    // A cylindrical drum (radius 5, 6 m) under a hemispherical dome.
    PolygonModel m;
    const int segments = 24;
    const int rings = 6;
    const double radius = 5.0;
    const double drum = 6.0;
    const int wall = m.add_curved(Surface{SurfaceKind::cylinder, Vec3d(0, 0, 0), radius, 0.0});
    const Vec3d centre(0, 0, drum);
    const int dome = m.add_curved(Surface{SurfaceKind::sphere, centre, radius, 0.0});
    add_disk(m, Vec3d(0, 0, 0), radius, segments, m.add_plane(), kDown);
    const auto on_sphere = [&](int ring, int i)
    {
        if (ring == rings)
        {
            return centre +
                   Vec3d(0, 0, radius);  // exact pole: every ring-top triangle must share it
        }
        const double polar =
            0.5 * std::numbers::pi * static_cast<double>(ring) / rings;  // elevation
        const double azimuth = 2.0 * std::numbers::pi * (i % segments) / segments;
        return centre + Vec3d(radius * std::cos(polar) * std::cos(azimuth),
                              radius * std::cos(polar) * std::sin(azimuth),
                              radius * std::sin(polar));
    };
    for (int i = 0; i < segments; ++i)
    {
        const Vec3d p0 = on_sphere(0, i) - Vec3d(0, 0, drum);
        const Vec3d p1 = on_sphere(0, i + 1) - Vec3d(0, 0, drum);
        m.add({p0, p1, on_sphere(0, i + 1), on_sphere(0, i)}, wall, (p0 + p1) * 0.5);
        for (int r = 0; r < rings; ++r)
        {
            const Vec3d a = on_sphere(r, i);
            const Vec3d b = on_sphere(r, i + 1);
            const Vec3d c = on_sphere(r + 1, i + 1);
            const Vec3d d = on_sphere(r + 1, i);
            if (r + 1 == rings)
            {
                m.add({a, b, c}, dome, a - centre);
            }
            else
            {
                m.add({a, b, c}, dome, a - centre);
                m.add({a, c, d}, dome, a - centre);
            }
        }
    }
    return m;
}

PolygonModel make_block()
{
    // Four touching houses along x (8 m wide, 10 m deep, flat roofs of different heights) standing
    // on a ground plane with a 5 m margin. Like a photogrammetric mesh, the block is one surface:
    // no party walls inside, the exposed steps between roofs are walls of their own.
    PolygonModel m;
    const double heights[4] = {9.0, 6.0, 11.0, 7.0};
    const double width = 8.0;
    const double depth = 10.0;
    const double length = 4 * width;
    const int ground = m.add_plane();
    add_rectangle_z(m, -5, -5, length + 5, 0, 0, ground, kUp);
    add_rectangle_z(m, -5, depth, length + 5, depth + 5, 0, ground, kUp);
    add_rectangle_z(m, -5, 0, 0, depth, 0, ground, kUp);
    add_rectangle_z(m, length, 0, length + 5, depth, 0, ground, kUp);
    const int south = m.add_plane();
    const int north = m.add_plane();
    for (int i = 0; i < 4; ++i)
    {
        const double x0 = width * i;
        const double x1 = x0 + width;
        const double h = heights[i];
        m.add({{x0, 0, 0}, {x1, 0, 0}, {x1, 0, h}, {x0, 0, h}}, south, Vec3d(0, -1, 0));
        m.add({{x0, depth, 0}, {x1, depth, 0}, {x1, depth, h}, {x0, depth, h}}, north,
              Vec3d(0, 1, 0));
        add_rectangle_z(m, x0, 0, x1, depth, h, m.add_plane(), kUp);
        if (i + 1 < 4)
        {
            const double lo = std::min(h, heights[i + 1]);
            const double hi = std::max(h, heights[i + 1]);
            const Vec3d hint = h > heights[i + 1] ? Vec3d(1, 0, 0) : Vec3d(-1, 0, 0);
            m.add({{x1, 0, lo}, {x1, depth, lo}, {x1, depth, hi}, {x1, 0, hi}}, m.add_plane(),
                  hint);
        }
    }
    m.add({{0, 0, 0}, {0, depth, 0}, {0, depth, heights[0]}, {0, 0, heights[0]}}, m.add_plane(),
          Vec3d(-1, 0, 0));
    m.add(
        {{length, 0, 0}, {length, depth, 0}, {length, depth, heights[3]}, {length, 0, heights[3]}},
        m.add_plane(), Vec3d(1, 0, 0));
    return m;
}

PolygonModel make_torus()
{
    PolygonModel m;
    const int nu = 16;
    const int nv = 8;
    const double major = 3.0;
    const double minor = 1.0;
    const Vec3d centre(0, 0, 1);
    const int surface = m.add_curved(Surface{SurfaceKind::torus, centre, major, minor});
    const auto at = [&](int i, int j)
    {
        const double u = 2.0 * std::numbers::pi * (i % nu) / nu;
        const double v = 2.0 * std::numbers::pi * (j % nv) / nv;
        return centre + Vec3d((major + minor * std::cos(v)) * std::cos(u),
                              (major + minor * std::cos(v)) * std::sin(u), minor * std::sin(v));
    };
    for (int i = 0; i < nu; ++i)
    {
        for (int j = 0; j < nv; ++j)
        {
            const Vec3d a = at(i, j);
            const Vec3d b = at(i + 1, j);
            const Vec3d c = at(i + 1, j + 1);
            const Vec3d d = at(i, j + 1);
            const double u = 2.0 * std::numbers::pi * (i + 0.5) / nu;
            const Vec3d ring_centre = centre + Vec3d(major * std::cos(u), major * std::sin(u), 0.0);
            const Vec3d hint = (a + b + c + d) * 0.25 - ring_centre;
            m.add({a, b, c}, surface, hint);
            m.add({a, c, d}, surface, hint);
        }
    }
    return m;
}

PolygonModel make_faceted_torus()
{
    // A polyhedral torus: a square cross-section (radii 2..4 m, 2 m high) swept around the z axis
    // in 12 steps. Every quad between two steps is planar (an isosceles trapezoid), so the truth is
    // 24 wall planes plus the top and bottom annuli: 26 planes on 48 corners, which a simplifier
    // can reach at about the 50 vertices of the paper's Table 3 (our reading of its torus).
    PolygonModel m;
    const int sectors = 12;
    const double inner = 2.0;
    const double outer = 4.0;
    const double height = 2.0;
    const int top = m.add_plane();
    const int bottom = m.add_plane();
    const auto at = [&](int i, double radius, double z)
    {
        const double a = 2.0 * std::numbers::pi * (i % sectors) / sectors;
        return Vec3d(radius * std::cos(a), radius * std::sin(a), z);
    };
    for (int i = 0; i < sectors; ++i)
    {
        const double mid = 2.0 * std::numbers::pi * (i + 0.5) / sectors;
        const Vec3d radial(std::cos(mid), std::sin(mid), 0.0);
        m.add({at(i, inner, height), at(i + 1, inner, height), at(i + 1, outer, height),
               at(i, outer, height)},
              top, kUp);
        m.add({at(i, inner, 0.0), at(i + 1, inner, 0.0), at(i + 1, outer, 0.0), at(i, outer, 0.0)},
              bottom, kDown);
        m.add({at(i, outer, 0.0), at(i + 1, outer, 0.0), at(i + 1, outer, height),
               at(i, outer, height)},
              m.add_plane(), radial);
        m.add({at(i, inner, 0.0), at(i + 1, inner, 0.0), at(i + 1, inner, height),
               at(i, inner, height)},
              m.add_plane(), -radial);
    }
    return m;
}

}  // namespace detail
}  // namespace citylod::synth

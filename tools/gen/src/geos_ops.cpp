#include "geos_ops.h"

#include <algorithm>
#include <geos_c.h>
#include <map>
#include <memory>

namespace citylod::gen::detail
{
namespace
{

// One reentrant GEOS context per call: no global state, safe from several threads.
class Context
{
public:
    Context() : handle_(GEOS_init_r()) {}
    ~Context() { GEOS_finish_r(handle_); }
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    [[nodiscard]] GEOSContextHandle_t get() const { return handle_; }

private:
    GEOSContextHandle_t handle_;
};

struct GeometryDeleter
{
    GEOSContextHandle_t context;
    void operator()(GEOSGeometry* geometry) const { GEOSGeom_destroy_r(context, geometry); }
};
using Geometry = std::unique_ptr<GEOSGeometry, GeometryDeleter>;

GEOSGeometry* make_ring(GEOSContextHandle_t context, const Ring2& ring)
{
    GEOSCoordSequence* sequence =
        GEOSCoordSeq_create_r(context, static_cast<unsigned>(ring.size() + 1), 2);
    for (std::size_t i = 0; i <= ring.size(); ++i)
    {
        const Point2& p = ring[i % ring.size()];
        GEOSCoordSeq_setXY_r(context, sequence, static_cast<unsigned>(i), p[0], p[1]);
    }
    return GEOSGeom_createLinearRing_r(context, sequence);
}

Geometry make_polygon(GEOSContextHandle_t context, const std::vector<Ring2>& rings)
{
    GEOSGeometry* shell = make_ring(context, rings[0]);
    std::vector<GEOSGeometry*> holes;
    for (std::size_t r = 1; r < rings.size(); ++r)
    {
        holes.push_back(make_ring(context, rings[r]));
    }
    return Geometry(
        GEOSGeom_createPolygon_r(context, shell, holes.data(), static_cast<unsigned>(holes.size())),
        GeometryDeleter{context});
}

Ring2 ring_points(GEOSContextHandle_t context, const GEOSGeometry* ring)
{
    Ring2 out;
    const GEOSCoordSequence* sequence = GEOSGeom_getCoordSeq_r(context, ring);
    unsigned size = 0;
    GEOSCoordSeq_getSize_r(context, sequence, &size);
    for (unsigned i = 0; i + 1 < size; ++i)
    {
        double x = 0.0;
        double y = 0.0;
        GEOSCoordSeq_getXY_r(context, sequence, i, &x, &y);
        out.push_back({x, y});
    }
    return out;
}

}  // namespace

double signed_area(const Ring2& ring)
{
    double twice = 0.0;
    for (std::size_t i = 0; i < ring.size(); ++i)
    {
        const Point2& a = ring[i];
        const Point2& b = ring[(i + 1) % ring.size()];
        twice += a[0] * b[1] - b[0] * a[1];
    }
    return 0.5 * twice;
}

bool polygon_is_valid(const std::vector<Ring2>& rings)
{
    if (rings.empty() || rings[0].size() < 3)
    {
        return false;
    }
    const Context context;
    const Geometry polygon = make_polygon(context.get(), rings);
    return polygon && GEOSisValid_r(context.get(), polygon.get()) == 1;
}

Result<std::vector<std::array<std::uint32_t, 3>>> constrained_triangulation(
    const std::vector<Ring2>& rings, const std::string& what)
{
    if (rings.empty() || rings[0].size() < 3)
    {
        return Status::error(Errc::parse_error, what + ": polygon with fewer than 3 corners");
    }
    const Context context;
    const Geometry polygon = make_polygon(context.get(), rings);
    if (!polygon || GEOSisValid_r(context.get(), polygon.get()) != 1)
    {
        return Status::error(Errc::parse_error,
                             what + ": not a valid polygon (self-intersecting or holes touching)");
    }
    const Geometry triangles(GEOSConstrainedDelaunayTriangulation_r(context.get(), polygon.get()),
                             GeometryDeleter{context.get()});
    if (!triangles)
    {
        return Status::error(Errc::parse_error, what + ": triangulation failed");
    }
    // GEOS copies the input coordinates, so each corner maps back to its ring point exactly.
    std::map<Point2, std::uint32_t> index_of;
    std::uint32_t next = 0;
    for (const Ring2& ring : rings)
    {
        for (const Point2& p : ring)
        {
            index_of.emplace(p, next++);
        }
    }
    std::vector<std::array<std::uint32_t, 3>> out;
    const int count = GEOSGetNumGeometries_r(context.get(), triangles.get());
    for (int t = 0; t < count; ++t)
    {
        const GEOSGeometry* triangle = GEOSGetGeometryN_r(context.get(), triangles.get(), t);
        const Ring2 corners =
            ring_points(context.get(), GEOSGetExteriorRing_r(context.get(), triangle));
        if (corners.size() != 3)
        {
            return Status::error(Errc::parse_error, what + ": triangulation gave a non-triangle");
        }
        std::array<std::uint32_t, 3> tri{};
        for (std::size_t k = 0; k < 3; ++k)
        {
            const auto it = index_of.find(corners[k]);
            if (it == index_of.end())
            {
                return Status::error(Errc::parse_error, what + ": triangulation moved a corner");
            }
            tri[k] = it->second;
        }
        if (signed_area(corners) < 0.0)
        {
            std::swap(tri[1], tri[2]);
        }
        out.push_back(tri);
    }
    return out;
}

Result<std::vector<Ring2>> union_outlines(const std::vector<Ring2>& rings, const std::string& what)
{
    const Context context;
    std::vector<GEOSGeometry*> parts;
    for (const Ring2& ring : rings)
    {
        if (ring.size() >= 3)
        {
            parts.push_back(make_polygon(context.get(), {ring}).release());
        }
    }
    if (parts.empty())
    {
        return Status::error(Errc::parse_error, what + ": no footprint polygon");
    }
    const Geometry collection(
        GEOSGeom_createCollection_r(context.get(), GEOS_GEOMETRYCOLLECTION, parts.data(),
                                    static_cast<unsigned>(parts.size())),
        GeometryDeleter{context.get()});
    const Geometry merged(GEOSUnaryUnion_r(context.get(), collection.get()),
                          GeometryDeleter{context.get()});
    if (!merged)
    {
        return Status::error(Errc::parse_error, what + ": footprint union failed");
    }
    std::vector<Ring2> out;
    const int count = GEOSGetNumGeometries_r(context.get(), merged.get());
    for (int g = 0; g < count; ++g)
    {
        const GEOSGeometry* part = GEOSGetGeometryN_r(context.get(), merged.get(), g);
        if (GEOSGeomTypeId_r(context.get(), part) != GEOS_POLYGON)
        {
            continue;
        }
        Ring2 ring = ring_points(context.get(), GEOSGetExteriorRing_r(context.get(), part));
        if (signed_area(ring) < 0.0)
        {
            std::reverse(ring.begin(), ring.end());
        }
        out.push_back(std::move(ring));
    }
    if (out.empty())
    {
        return Status::error(Errc::parse_error, what + ": footprint union is empty");
    }
    return out;
}

Result<std::vector<std::array<Point2, 3>>> triangulate_difference(const Ring2& outer,
                                                                  const std::vector<Ring2>& holes,
                                                                  const std::string& what)
{
    const Context context;
    std::vector<GEOSGeometry*> parts;
    for (const Ring2& ring : holes)
    {
        if (ring.size() >= 3)
        {
            parts.push_back(make_polygon(context.get(), {ring}).release());
        }
    }
    const Geometry collection(
        GEOSGeom_createCollection_r(context.get(), GEOS_GEOMETRYCOLLECTION, parts.data(),
                                    static_cast<unsigned>(parts.size())),
        GeometryDeleter{context.get()});
    const Geometry merged(GEOSUnaryUnion_r(context.get(), collection.get()),
                          GeometryDeleter{context.get()});
    const Geometry shell = make_polygon(context.get(), {outer});
    if (!merged || !shell)
    {
        return Status::error(Errc::parse_error, what + ": footprint union failed");
    }
    const Geometry ground(GEOSDifference_r(context.get(), shell.get(), merged.get()),
                          GeometryDeleter{context.get()});
    if (!ground)
    {
        return Status::error(Errc::parse_error, what + ": ground difference failed");
    }
    const Geometry triangles(GEOSConstrainedDelaunayTriangulation_r(context.get(), ground.get()),
                             GeometryDeleter{context.get()});
    if (!triangles)
    {
        return Status::error(Errc::parse_error, what + ": triangulation failed");
    }
    std::vector<std::array<Point2, 3>> out;
    const int count = GEOSGetNumGeometries_r(context.get(), triangles.get());
    for (int t = 0; t < count; ++t)
    {
        const GEOSGeometry* triangle = GEOSGetGeometryN_r(context.get(), triangles.get(), t);
        Ring2 corners = ring_points(context.get(), GEOSGetExteriorRing_r(context.get(), triangle));
        if (corners.size() != 3)
        {
            return Status::error(Errc::parse_error, what + ": triangulation gave a non-triangle");
        }
        if (signed_area(corners) < 0.0)
        {
            std::swap(corners[1], corners[2]);
        }
        out.push_back({corners[0], corners[1], corners[2]});
    }
    return out;
}

}  // namespace citylod::gen::detail

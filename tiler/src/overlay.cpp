// Triangle overlay (see overlay.h). A triangle is handled in one of two ways:
// - not vertical: polygon vertices near its edges split those edges, those inside become Steiner
//   points of a sub-triangulation, so that every outline segment crossing a sub-triangle crosses
//   it from side to side; each sub-triangle is then cut along the lines of its crossing segments
//   (Sutherland-Hodgman splits of convex polygons);
// - vertical (a facade, whose projection is a segment g): cut by vertical planes where outline
//   segments cross g and where polygon vertices lie on g.
// Cut points on an edge are computed from the edge's canonical endpoints (carrier) and the cut, so
// the neighbour of the edge finds the same point.

#include "detail/overlay.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

namespace citylod::tiler::detail
{
namespace
{

bool lex_less(const Vec3d& a, const Vec3d& b)
{
    if (a[0] != b[0])
    {
        return a[0] < b[0];
    }
    if (a[1] != b[1])
    {
        return a[1] < b[1];
    }
    return a[2] < b[2];
}

double cross2(double ax, double ay, double bx, double by)
{
    return ax * by - ay * bx;
}

double snap(double value)
{
    return std::abs(value) <= kOnLine_m ? 0.0 : value;
}

// A triangle whose projection is thinner than kOnOutline_m is a facade for the ownership rule
// (cells.h), whichever way it is cut (the vertical planes of the vertical case need a projection
// thinner than the on-line band).
bool is_facade(double area2, double longest)
{
    return std::abs(area2) <= kOnOutline_m * longest;
}

struct Cut
{
    bool vertex = false;        //!< a vertical plane through a polygon vertex (vertical triangles)
    std::uint32_t segment = 0;  //!< segment index (segment cuts)
    Point2 c{};                 //!< vertex cuts: the vertex
    Point2 u{};                 //!< vertex cuts: unit direction of the facade's projection
};

//! What an edge of a piece lies on: a point pair (a triangle edge or an inner edge of the
//! sub-triangulation, endpoints canonical), or a cut.
struct Carrier
{
    bool on_cut = false;
    std::uint32_t a = 0;
    std::uint32_t b = 0;
    std::uint32_t cut = 0;
};

struct Poly
{
    std::vector<std::uint32_t> v;
    std::vector<Carrier> c;  //!< c[i] carries the edge v[i] -> v[i+1]
    std::uint32_t sub = 0;   //!< the sub-triangle it lies in
};

class Overlay
{
public:
    Overlay(const Vec3d& a, const Vec3d& b, const Vec3d& c, const CellIndex& cells,
            std::vector<std::uint32_t> segments)
        : cells_(cells), segments_(std::move(segments))
    {
        pts_ = {a, b, c};
    }

    void run(std::vector<Piece>& out)
    {
        collect_vertices();
        const double area2 = cross2(pts_[1][0] - pts_[0][0], pts_[1][1] - pts_[0][1],
                                    pts_[2][0] - pts_[0][0], pts_[2][1] - pts_[0][1]);
        double longest = 0.0;
        for (int k = 0; k < 3; ++k)
        {
            longest = std::max(longest, dist2(pts_[static_cast<std::size_t>(k)],
                                              pts_[static_cast<std::size_t>((k + 1) % 3)]));
        }
        if (longest <= kOnLine_m)
        {
            whole(out);
            return;
        }
        facade_ = is_facade(area2, longest);
        if (std::abs(area2) <= 2.0 * kOnLine_m * longest)
        {
            vertical(longest);
        }
        else
        {
            orientation_ = area2 > 0.0 ? 1.0 : -1.0;
            area2_ = area2;
            flat();
        }
        emit(out);
    }

private:
    static double dist2(const Vec3d& p, const Vec3d& q)
    {
        return std::hypot(q[0] - p[0], q[1] - p[1]);
    }

    void whole(std::vector<Piece>& out) const
    {
        const double x = (pts_[0][0] + pts_[1][0] + pts_[2][0]) / 3.0;
        const double y = (pts_[0][1] + pts_[1][1] + pts_[2][1]) / 3.0;
        out.push_back(Piece{{pts_[0], pts_[1], pts_[2]}, cells_.owner(x, y)});
    }

    void collect_vertices()
    {
        vertices_.clear();
        for (std::uint32_t s : segments_)
        {
            vertices_.push_back(cells_.segment(s).a);
            vertices_.push_back(cells_.segment(s).b);
        }
        std::sort(vertices_.begin(), vertices_.end());
        vertices_.erase(std::unique(vertices_.begin(), vertices_.end()), vertices_.end());
    }

    Carrier point_carrier(std::uint32_t a, std::uint32_t b) const
    {
        return lex_less(pts_[b], pts_[a]) ? Carrier{false, b, a, 0} : Carrier{false, a, b, 0};
    }

    //! Point of T's plane above (x, y), by barycentric coordinates in T's projection.
    Vec3d lift(double x, double y) const
    {
        const Vec3d& a = pts_[0];
        const Vec3d& b = pts_[1];
        const Vec3d& c = pts_[2];
        const double la = cross2(b[0] - x, b[1] - y, c[0] - x, c[1] - y) / area2_;
        const double lb = cross2(c[0] - x, c[1] - y, a[0] - x, a[1] - y) / area2_;
        const double lc = 1.0 - la - lb;
        return Vec3d(x, y, la * a[2] + lb * b[2] + lc * c[2]);
    }

    //! Projection of (x, y) on the carrier edge (a, b), as a point of that edge.
    Vec3d project_on(const Carrier& edge, const Point2& p) const
    {
        const Vec3d& a = pts_[edge.a];
        const Vec3d& b = pts_[edge.b];
        const double dx = b[0] - a[0];
        const double dy = b[1] - a[1];
        const double t =
            std::clamp(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
        return a + t * (b - a);
    }

    double raw_value(std::uint32_t cut, const Vec3d& p) const
    {
        const Cut& k = cuts_[cut];
        if (k.vertex)
        {
            return (p[0] - k.c[0]) * k.u[0] + (p[1] - k.c[1]) * k.u[1];
        }
        return line_distance(cells_.segment(k.segment), p[0], p[1]);
    }

    std::uint32_t add_point(const Vec3d& p)
    {
        pts_.push_back(p);
        return static_cast<std::uint32_t>(pts_.size() - 1);
    }

    //! The point where \p cut crosses the piece edge (p, q) lying on \p carrier.
    std::uint32_t crossing(const Carrier& carrier, std::uint32_t cut, std::uint32_t p,
                           std::uint32_t q)
    {
        const auto key = carrier.on_cut ? std::make_tuple(1U, std::min(carrier.cut, cut),
                                                          std::max(carrier.cut, cut), 0U)
                                        : std::make_tuple(0U, carrier.a, carrier.b, cut);
        const auto found = crossings_.find(key);
        if (found != crossings_.end())
        {
            return found->second;
        }
        Vec3d x;
        const Cut& k = cuts_[cut];
        if (!carrier.on_cut)
        {
            const Vec3d& a = pts_[carrier.a];
            const Vec3d& b = pts_[carrier.b];
            if (k.vertex)
            {
                x = project_on(carrier, k.c);
            }
            else
            {
                const double da = raw_value(cut, a);
                const double db = raw_value(cut, b);
                x = a + (da / (da - db)) * (b - a);
            }
        }
        else if (!vertical_ && !k.vertex && !cuts_[carrier.cut].vertex)
        {
            // Two outline lines meet inside the triangle: their intersection, lifted.
            const Segment& s1 = cells_.segment(cuts_[std::min(carrier.cut, cut)].segment);
            const Segment& s2 = cells_.segment(cuts_[std::max(carrier.cut, cut)].segment);
            const double d1x = s1.b[0] - s1.a[0];
            const double d1y = s1.b[1] - s1.a[1];
            const double d2x = s2.b[0] - s2.a[0];
            const double d2y = s2.b[1] - s2.a[1];
            const double denom = cross2(d1x, d1y, d2x, d2y);
            if (std::abs(denom) > 0.0)
            {
                const double t = cross2(s2.a[0] - s1.a[0], s2.a[1] - s1.a[1], d2x, d2y) / denom;
                x = lift(s1.a[0] + t * d1x, s1.a[1] + t * d1y);
            }
            else
            {
                x = interpolate(cut, p, q);
            }
        }
        else
        {
            x = interpolate(cut, p, q);
        }
        const std::uint32_t index = add_point(x);
        crossings_.emplace(key, index);
        return index;
    }

    Vec3d interpolate(std::uint32_t cut, std::uint32_t p, std::uint32_t q) const
    {
        if (q < p)
        {
            std::swap(p, q);
        }
        const double dp = raw_value(cut, pts_[p]);
        const double dq = raw_value(cut, pts_[q]);
        return pts_[p] + (dp / (dp - dq)) * (pts_[q] - pts_[p]);
    }

    // --- flat (not vertical) triangles --------------------------------------------------------

    //! Signed distance of (x, y) to the projected edge (a, b) of a counter-clockwise-made
    //! triangle: positive inside.
    double inside_distance(const Vec3d& a, const Vec3d& b, double x, double y) const
    {
        const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
        return orientation_ * cross2(b[0] - a[0], b[1] - a[1], x - a[0], y - a[1]) / length;
    }

    struct SubTri
    {
        std::array<std::uint32_t, 3> v;
        std::array<Carrier, 3> c;
    };

    void split_sub_edge(std::size_t s, int j, std::uint32_t x)
    {
        const SubTri t = subs_[s];
        const auto ju = static_cast<std::size_t>(j);
        const std::uint32_t vj = t.v[ju];
        const std::uint32_t vj1 = t.v[(ju + 1) % 3];
        const std::uint32_t vj2 = t.v[(ju + 2) % 3];
        const Carrier inner = point_carrier(x, vj2);
        subs_[s] = SubTri{{vj, x, vj2}, {t.c[ju], inner, t.c[(ju + 2) % 3]}};
        subs_.push_back(SubTri{{x, vj1, vj2}, {t.c[ju], t.c[(ju + 1) % 3], inner}});
    }

    void insert_edge_point(std::uint32_t x)
    {
        // The sub-triangle edge on the original triangle's boundary that contains x.
        for (std::size_t s = 0; s < subs_.size(); ++s)
        {
            for (int j = 0; j < 3; ++j)
            {
                const Carrier& carrier = subs_[s].c[static_cast<std::size_t>(j)];
                if (carrier.on_cut || carrier.a > 2 || carrier.b > 2)
                {
                    continue;
                }
                const Vec3d& p = pts_[subs_[s].v[static_cast<std::size_t>(j)]];
                const Vec3d& q = pts_[subs_[s].v[static_cast<std::size_t>((j + 1) % 3)]];
                const Vec3d& xp = pts_[x];
                const double dx = q[0] - p[0];
                const double dy = q[1] - p[1];
                const double length2 = dx * dx + dy * dy;
                if (length2 <= 0.0)
                {
                    continue;
                }
                const double t = ((xp[0] - p[0]) * dx + (xp[1] - p[1]) * dy) / length2;
                const double off =
                    std::abs(cross2(dx, dy, xp[0] - p[0], xp[1] - p[1])) / std::sqrt(length2);
                if (t > 0.0 && t < 1.0 && off <= 2.0 * kOnLine_m)
                {
                    split_sub_edge(s, j, x);
                    return;
                }
            }
        }
    }

    void insert_steiner(const Point2& v)
    {
        for (std::size_t s = 0; s < subs_.size(); ++s)
        {
            const SubTri& t = subs_[s];
            std::array<double, 3> d{};
            for (std::size_t j = 0; j < 3; ++j)
            {
                d[j] = inside_distance(pts_[t.v[j]], pts_[t.v[(j + 1) % 3]], v[0], v[1]);
            }
            if (*std::min_element(d.begin(), d.end()) < -kOnLine_m)
            {
                continue;
            }
            for (std::uint32_t k : t.v)
            {
                if (std::hypot(pts_[k][0] - v[0], pts_[k][1] - v[1]) <= kOnLine_m)
                {
                    return;  // already a vertex
                }
            }
            const auto j = static_cast<int>(std::min_element(d.begin(), d.end()) - d.begin());
            if (d[static_cast<std::size_t>(j)] <= kOnLine_m)
            {
                // On an inner edge: split it in both sub-triangles, at the projection on it.
                const std::uint32_t p = t.v[static_cast<std::size_t>(j)];
                const std::uint32_t q = t.v[static_cast<std::size_t>((j + 1) % 3)];
                const std::uint32_t x = add_point(project_on(point_carrier(p, q), v));
                std::size_t other = subs_.size();
                int other_j = 0;
                for (std::size_t o = 0; o < subs_.size() && other == subs_.size(); ++o)
                {
                    for (int k = 0; k < 3; ++k)
                    {
                        if (o != s && subs_[o].v[static_cast<std::size_t>(k)] == q &&
                            subs_[o].v[static_cast<std::size_t>((k + 1) % 3)] == p)
                        {
                            other = o;
                            other_j = k;
                        }
                    }
                }
                split_sub_edge(s, j, x);
                if (other < subs_.size())
                {
                    split_sub_edge(other, other_j, x);
                }
                return;
            }
            const std::uint32_t x = add_point(lift(v[0], v[1]));
            const SubTri old = t;
            const Carrier c0 = point_carrier(old.v[0], x);
            const Carrier c1 = point_carrier(old.v[1], x);
            const Carrier c2 = point_carrier(old.v[2], x);
            subs_[s] = SubTri{{old.v[0], old.v[1], x}, {old.c[0], c1, c0}};
            subs_.push_back(SubTri{{old.v[1], old.v[2], x}, {old.c[1], c2, c1}});
            subs_.push_back(SubTri{{old.v[2], old.v[0], x}, {old.c[2], c0, c2}});
            return;
        }
    }

    //! Does segment s cross sub-triangle t from side to side (a chord longer than the band)?
    bool crosses(const SubTri& t, const Segment& s) const
    {
        bool positive = false;
        bool negative = false;
        for (std::uint32_t k : t.v)
        {
            const double d = snap(line_distance(s, pts_[k][0], pts_[k][1]));
            positive = positive || d > 0.0;
            negative = negative || d < 0.0;
        }
        if (!positive || !negative)
        {
            return false;
        }
        const double dx = s.b[0] - s.a[0];
        const double dy = s.b[1] - s.a[1];
        double lo = 0.0;
        double hi = 1.0;
        for (std::size_t j = 0; j < 3; ++j)
        {
            const Vec3d& p = pts_[t.v[j]];
            const Vec3d& q = pts_[t.v[(j + 1) % 3]];
            const double ex = q[0] - p[0];
            const double ey = q[1] - p[1];
            // Inside: orientation * cross(e, point - p) >= 0, linear in the segment parameter.
            const double f0 = orientation_ * cross2(ex, ey, s.a[0] - p[0], s.a[1] - p[1]);
            const double f1 = orientation_ * cross2(ex, ey, dx, dy);
            if (f1 == 0.0)
            {
                if (f0 < 0.0)
                {
                    return false;
                }
                continue;
            }
            const double u = -f0 / f1;
            if (f1 > 0.0)
            {
                lo = std::max(lo, u);
            }
            else
            {
                hi = std::min(hi, u);
            }
        }
        return (hi - lo) * std::hypot(dx, dy) > kOnLine_m;
    }

    void flat()
    {
        std::array<Carrier, 3> edges{point_carrier(0, 1), point_carrier(1, 2), point_carrier(2, 0)};
        subs_.clear();
        subs_.push_back(SubTri{{0, 1, 2}, edges});
        std::vector<std::pair<std::pair<int, double>, Point2>> edge_points;
        std::vector<Point2> steiner;
        for (const Point2& v : vertices_)
        {
            bool near_corner = false;
            for (std::size_t k = 0; k < 3; ++k)
            {
                near_corner =
                    near_corner || std::hypot(pts_[k][0] - v[0], pts_[k][1] - v[1]) <= kOnLine_m;
            }
            if (near_corner)
            {
                continue;
            }
            std::array<double, 3> d{};
            for (std::size_t k = 0; k < 3; ++k)
            {
                d[k] = inside_distance(pts_[k], pts_[(k + 1) % 3], v[0], v[1]);
            }
            const auto k =
                static_cast<std::size_t>(std::min_element(d.begin(), d.end()) - d.begin());
            if (d[k] < -kOnLine_m)
            {
                continue;
            }
            if (d[k] > kOnLine_m)
            {
                steiner.push_back(v);
                continue;
            }
            const Carrier& e = edges[k];
            const Vec3d& a = pts_[e.a];
            const Vec3d& b = pts_[e.b];
            const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
            const double t =
                ((v[0] - a[0]) * (b[0] - a[0]) + (v[1] - a[1]) * (b[1] - a[1])) / (length * length);
            if (t * length > kOnLine_m && (1.0 - t) * length > kOnLine_m)
            {
                edge_points.push_back({{static_cast<int>(k), t}, v});
            }
        }
        std::sort(edge_points.begin(), edge_points.end());
        Vec3d previous(0.0, 0.0, 0.0);
        int previous_edge = -1;
        for (const auto& [where, v] : edge_points)
        {
            const Vec3d x = project_on(edges[static_cast<std::size_t>(where.first)], v);
            if (where.first == previous_edge &&
                std::hypot(x[0] - previous[0], x[1] - previous[1]) <= kOnLine_m)
            {
                continue;
            }
            previous = x;
            previous_edge = where.first;
            insert_edge_point(add_point(x));
        }
        for (const Point2& v : steiner)
        {
            insert_steiner(v);
        }

        polys_.clear();
        for (std::size_t s = 0; s < subs_.size(); ++s)
        {
            polys_.push_back(Poly{{subs_[s].v.begin(), subs_[s].v.end()},
                                  {subs_[s].c.begin(), subs_[s].c.end()},
                                  static_cast<std::uint32_t>(s)});
        }
        std::vector<char> relevant(subs_.size());
        for (std::uint32_t s : segments_)
        {
            const Segment& segment = cells_.segment(s);
            bool any = false;
            for (std::size_t t = 0; t < subs_.size(); ++t)
            {
                relevant[t] = crosses(subs_[t], segment) ? 1 : 0;
                any = any || relevant[t] != 0;
            }
            if (!any)
            {
                continue;
            }
            cuts_.push_back(Cut{false, s, {}, {}});
            apply_cut(static_cast<std::uint32_t>(cuts_.size() - 1), &relevant);
        }
    }

    // --- vertical triangles -------------------------------------------------------------------

    void vertical(double longest)
    {
        vertical_ = true;
        std::size_t p = 0;
        std::size_t q = 1;
        for (std::size_t k = 0; k < 3; ++k)
        {
            if (dist2(pts_[k], pts_[(k + 1) % 3]) == longest)
            {
                p = k;
                q = (k + 1) % 3;
            }
        }
        const Vec3d& g0 = pts_[p];
        const Vec3d& g1 = pts_[q];
        const Point2 u{(g1[0] - g0[0]) / longest, (g1[1] - g0[1]) / longest};
        for (const Point2& v : vertices_)
        {
            const double along = (v[0] - g0[0]) * u[0] + (v[1] - g0[1]) * u[1];
            const double off = std::abs(cross2(u[0], u[1], v[0] - g0[0], v[1] - g0[1]));
            if (off <= kOnLine_m && along > kOnLine_m && along < longest - kOnLine_m)
            {
                cuts_.push_back(Cut{true, 0, v, u});
            }
        }
        for (std::uint32_t s : segments_)
        {
            const Segment& segment = cells_.segment(s);
            const double dx = segment.b[0] - segment.a[0];
            const double dy = segment.b[1] - segment.a[1];
            const double denom = cross2(u[0], u[1], dx, dy);
            const double length = std::hypot(dx, dy);
            if (std::abs(denom) <= 1e-12 * length)
            {
                continue;  // parallel: along the facade, no cut
            }
            // g0 + along * u = a + w * (b - a)
            const double along = cross2(segment.a[0] - g0[0], segment.a[1] - g0[1], dx, dy) / denom;
            const double w = cross2(segment.a[0] - g0[0], segment.a[1] - g0[1], u[0], u[1]) / denom;
            if (along > kOnLine_m && along < longest - kOnLine_m && w * length > kOnLine_m &&
                (1.0 - w) * length > kOnLine_m)
            {
                cuts_.push_back(Cut{false, s, {}, {}});
            }
        }
        polys_.clear();
        polys_.push_back(
            Poly{{0, 1, 2}, {point_carrier(0, 1), point_carrier(1, 2), point_carrier(2, 0)}, 0});
        for (std::uint32_t k = 0; k < cuts_.size(); ++k)
        {
            apply_cut(k, nullptr);
        }
    }

    // --- cutting and output -------------------------------------------------------------------

    void apply_cut(std::uint32_t cut, const std::vector<char>* relevant)
    {
        std::vector<Poly> next;
        next.reserve(polys_.size() + 2);
        for (Poly& poly : polys_)
        {
            if (relevant != nullptr && (*relevant)[poly.sub] == 0)
            {
                next.push_back(std::move(poly));
                continue;
            }
            split(poly, cut, next);
        }
        polys_.swap(next);
    }

    void split(Poly& poly, std::uint32_t cut, std::vector<Poly>& out)
    {
        const std::size_t n = poly.v.size();
        std::vector<double> s(n);
        bool positive = false;
        bool negative = false;
        for (std::size_t i = 0; i < n; ++i)
        {
            s[i] = snap(raw_value(cut, pts_[poly.v[i]]));
            positive = positive || s[i] > 0.0;
            negative = negative || s[i] < 0.0;
        }
        if (!positive || !negative)
        {
            out.push_back(std::move(poly));
            return;
        }
        const Carrier along_cut{true, 0, 0, cut};
        for (const double side : {1.0, -1.0})
        {
            Poly part;
            part.sub = poly.sub;
            for (std::size_t i = 0; i < n; ++i)
            {
                const std::size_t j = (i + 1) % n;
                const double si = side * s[i];
                const double sj = side * s[j];
                if (si > 0.0)
                {
                    part.v.push_back(poly.v[i]);
                    part.c.push_back(poly.c[i]);
                }
                else if (si == 0.0)
                {
                    part.v.push_back(poly.v[i]);
                    part.c.push_back(sj < 0.0 ? along_cut : poly.c[i]);
                }
                if (si * sj < 0.0)
                {
                    part.v.push_back(crossing(poly.c[i], cut, poly.v[i], poly.v[j]));
                    part.c.push_back(si > 0.0 ? along_cut : poly.c[i]);
                }
            }
            if (part.v.size() >= 3)
            {
                out.push_back(std::move(part));
            }
        }
    }

    void emit(std::vector<Piece>& out) const
    {
        for (const Poly& poly : polys_)
        {
            Piece piece;
            double x = 0.0;
            double y = 0.0;
            for (std::uint32_t v : poly.v)
            {
                piece.polygon.push_back(pts_[v]);
                x += pts_[v][0];
                y += pts_[v][1];
            }
            const auto n = static_cast<double>(poly.v.size());
            piece.owner = facade_ ? cells_.facade_owner(piece.polygon) : cells_.owner(x / n, y / n);
            out.push_back(std::move(piece));
        }
    }

    const CellIndex& cells_;
    std::vector<Vec3d> pts_;
    std::vector<std::uint32_t> segments_;
    std::vector<Point2> vertices_;
    std::vector<Cut> cuts_;
    std::vector<SubTri> subs_;
    std::vector<Poly> polys_;
    std::map<std::tuple<unsigned, std::uint32_t, std::uint32_t, std::uint32_t>, std::uint32_t>
        crossings_;
    double orientation_ = 1.0;
    double area2_ = 1.0;
    bool vertical_ = false;  //!< projects to a segment: cut by vertical planes
    bool facade_ = false;    //!< thinner than kOnOutline_m seen from above: facade ownership
};

}  // namespace

bool zero_area_triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    const Vec3d ab = b - a;
    const Vec3d ac = c - a;
    const Vec3d bc = c - b;
    const double longest_sq = std::max({ab.sqrnorm(), ac.sqrnorm(), bc.sqrnorm()});
    const double limit = kZeroAreaRatio * longest_sq;
    return OpenMesh::cross(ab, ac).sqrnorm() <= limit * limit;
}

void overlay_triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c, const CellIndex& cells,
                      std::vector<Piece>& out)
{
    if (cells.empty())
    {
        out.push_back(Piece{{a, b, c}, -1});
        return;
    }
    // Most triangles are far from any outline: one owner, no allocation beyond the piece. A
    // facade looks farther: it may belong to an outline it stands just outside of.
    double longest = 0.0;
    for (const auto& [p, q] : {std::pair{&a, &b}, std::pair{&b, &c}, std::pair{&c, &a}})
    {
        longest = std::max(longest, std::hypot((*q)[0] - (*p)[0], (*q)[1] - (*p)[1]));
    }
    const double area2 = cross2(b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
    const bool facade = is_facade(area2, longest);
    const double reach = facade ? kOnOutline_m : 0.0;
    thread_local std::vector<std::uint32_t> segments;
    cells.segments_near(std::min({a[0], b[0], c[0]}) - reach, std::min({a[1], b[1], c[1]}) - reach,
                        std::max({a[0], b[0], c[0]}) + reach, std::max({a[1], b[1], c[1]}) + reach,
                        segments);
    if (segments.empty())
    {
        out.push_back(
            Piece{{a, b, c}, cells.owner((a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0)});
        return;
    }
    Overlay overlay(a, b, c, cells, segments);
    overlay.run(out);
}

void triangulate_piece(const std::vector<Vec3d>& polygon, std::vector<std::array<Vec3d, 3>>& out)
{
    const std::size_t n = polygon.size();
    if (n < 3)
    {
        return;
    }
    bool fan_ok = true;
    for (std::size_t i = 1; i + 1 < n && fan_ok; ++i)
    {
        fan_ok = !zero_area_triangle(polygon[0], polygon[i], polygon[i + 1]);
    }
    if (fan_ok || n == 3)
    {
        for (std::size_t i = 1; i + 1 < n; ++i)
        {
            out.push_back({polygon[0], polygon[i], polygon[i + 1]});
        }
        return;
    }
    Vec3d centre(0.0, 0.0, 0.0);
    for (const Vec3d& p : polygon)
    {
        centre += p;
    }
    centre /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        const Vec3d& p = polygon[i];
        const Vec3d& q = polygon[(i + 1) % n];
        if (p != q)
        {
            out.push_back({centre, p, q});
        }
    }
}

}  // namespace citylod::tiler::detail

#pragma once
// The 2D footprint cells of the `footprints` split and the questions the clipping asks of them:
// which outline segments are near, and who owns a point.
//
// A building has one or two cells: its footprint (priority 0) and, with a margin, its buffered
// footprint (priority 1). A point belongs to the first footprint (by building index) containing
// it, else to the first footprint whose outline it lies on (within kOnLine_m), else likewise for
// the buffers, else to nobody (the remainder). This rule gives every point exactly one owner, so
// overlapping or touching footprints and buffers can never share or lose a face. Facades get one
// more chance (facade_owner): a piece of a facade (a triangle thinner than kOnOutline_m seen from
// above) lying entirely within kOnOutline_m outside an outline belongs to that footprint.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::tiler::detail
{

using Point2 = std::array<double, 2>;

//! Half-width of the band in which a point counts as on a line or outline, in metres: well above
//! the rounding of coordinates up to 1e7 m (about 1e-9 m), well below any real geometry.
inline constexpr double kOnLine_m = 1e-6;

//! A facade this close outside a footprint, over its whole width, still belongs to it: walls
//! standing on the outline stay with their building when rounding or the seam weld moves them by
//! a hair. Only facades get this band: whether a vertical face is on one side of an outline or the
//! other is ill-conditioned, while any other face is cut exactly. Far below any real misfit
//! between footprints and meshes (that is what footprint_margin_m is for).
inline constexpr double kOnOutline_m = 1e-3;

struct Ring
{
    std::vector<Point2> points;  //!< closed implicitly: the last point is not repeated
};

struct Cell
{
    std::int32_t building = -1;
    std::int32_t priority = 0;     //!< 0 footprint, 1 buffer
    std::vector<Ring> rings;       //!< outer rings and holes of a (multi)polygon, even-odd rule
    std::array<double, 4> bbox{};  //!< minx, miny, maxx, maxy
};

//! An outline edge with its endpoints in lexicographic order, so the same edge of two touching
//! cells gives the same line, bit for bit.
struct Segment
{
    Point2 a;
    Point2 b;
    std::uint32_t cell = 0;
};

//! Signed distance of (x, y) to the line of a segment (positive on the left of a -> b).
[[nodiscard]] double line_distance(const Segment& s, double x, double y);

class CellIndex
{
public:
    CellIndex() = default;
    //! \p cells must be sorted by (priority, building).
    explicit CellIndex(std::vector<Cell> cells);

    [[nodiscard]] const std::vector<Cell>& cells() const { return cells_; }
    [[nodiscard]] const Segment& segment(std::uint32_t index) const { return segments_[index]; }
    [[nodiscard]] bool empty() const { return cells_.empty(); }

    //! Segments whose bbox overlaps the rectangle grown by kOnLine_m, sorted.
    void segments_near(double minx, double miny, double maxx, double maxy,
                       std::vector<std::uint32_t>& out) const;
    //! The building owning (x, y) by the rule above, or -1.
    [[nodiscard]] std::int32_t owner(double x, double y) const;
    //! The owner of a facade piece (\p polygon, convex, its corners' mean inside it): the owner
    //! of that mean, else the first footprint (then buffer) whose outline every corner is within
    //! kOnOutline_m of.
    [[nodiscard]] std::int32_t facade_owner(std::span<const Vec3d> polygon) const;

private:
    //! Even-odd inside, and the distance to the outline.
    [[nodiscard]] bool locate(const Cell& cell, double x, double y, double& distance) const;
    void cells_near(double x, double y, std::vector<std::uint32_t>& out) const;

    std::vector<Cell> cells_;
    std::vector<Segment> segments_;
    double x0_ = 0.0;
    double y0_ = 0.0;
    double size_ = 1.0;
    int nx_ = 0;
    int ny_ = 0;
    std::vector<std::uint32_t> segment_offsets_;
    std::vector<std::uint32_t> segment_items_;
    std::vector<std::uint32_t> cell_offsets_;
    std::vector<std::uint32_t> cell_items_;
};

}  // namespace citylod::tiler::detail

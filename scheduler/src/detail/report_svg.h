#pragma once
//! \file report_svg.h
//! Small inline SVG drawings of the run report.

#include <limits>
#include <span>
#include <string>

#include "citylod/core/mesh.h"

namespace citylod::scheduler::detail
{

//! One LOD of a manifest entry; NaN where the manifest has no value.
struct LodPoint
{
    double vertices = std::numeric_limits<double>::quiet_NaN();
    double faces = std::numeric_limits<double>::quiet_NaN();
    double mean = std::numeric_limits<double>::quiet_NaN();
    double rms = std::numeric_limits<double>::quiet_NaN();
    double hausdorff = std::numeric_limits<double>::quiet_NaN();
};

//! Histogram of \p values (finite, >= 0) in ten equal bins from 0 to the largest value.
[[nodiscard]] std::string histogram_svg(std::span<const double> values, const std::string& label);

//! Hausdorff (and RMS) error against vertex count over a building's LODs, log-scaled vertices.
[[nodiscard]] std::string error_curve_svg(std::span<const LodPoint> lods);

//! The mesh seen from above, faces shaded by slope, drawn lowest first.
[[nodiscard]] std::string top_view_svg(const Mesh& mesh);

}  // namespace citylod::scheduler::detail

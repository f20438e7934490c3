#include "detail/report_svg.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace citylod::scheduler::detail
{
namespace
{

std::string fixed(double value, int digits = 1)
{
    char text[48];
    std::snprintf(text, sizeof(text), "%.*f", digits, value);
    return text;
}

std::string short_number(double value)
{
    char text[48];
    std::snprintf(text, sizeof(text), "%.3g", value);
    return text;
}

}  // namespace

std::string histogram_svg(std::span<const double> values, const std::string& label)
{
    constexpr int bins = 10;
    constexpr double width = 420.0;
    constexpr double height = 160.0;
    constexpr double left = 40.0;
    constexpr double bottom = 30.0;
    double top_value = 0.0;
    for (const double v : values)
    {
        top_value = std::max(top_value, v);
    }
    std::vector<int> counts(bins, 0);
    for (const double v : values)
    {
        const int bin =
            top_value > 0.0 ? std::min(bins - 1, static_cast<int>(v / top_value * bins)) : 0;
        ++counts[static_cast<std::size_t>(std::max(bin, 0))];
    }
    const int most = *std::max_element(counts.begin(), counts.end());
    const double plot_w = width - left - 10.0;
    const double plot_h = height - bottom - 10.0;
    std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed(width, 0) +
                      "\" height=\"" + fixed(height, 0) + "\" role=\"img\"><title>" + label +
                      " histogram</title>";
    for (int b = 0; b < bins; ++b)
    {
        const double h = most > 0 ? plot_h * counts[static_cast<std::size_t>(b)] / most : 0.0;
        const double x = left + plot_w * b / bins;
        svg += "<rect x=\"" + fixed(x + 1.0) + "\" y=\"" + fixed(10.0 + plot_h - h) +
               "\" width=\"" + fixed(plot_w / bins - 2.0) + "\" height=\"" + fixed(h) +
               "\" fill=\"#4a7ab0\"><title>" + std::to_string(counts[static_cast<std::size_t>(b)]) +
               " buildings</title></rect>";
    }
    const double axis_y = 10.0 + plot_h;
    svg += "<line x1=\"" + fixed(left) + "\" y1=\"" + fixed(axis_y) + "\" x2=\"" +
           fixed(left + plot_w) + "\" y2=\"" + fixed(axis_y) + "\" stroke=\"#333\"/>";
    svg += "<text x=\"" + fixed(left) + "\" y=\"" + fixed(axis_y + 14.0) +
           "\" font-size=\"11\">0</text>";
    svg += "<text x=\"" + fixed(left + plot_w) + "\" y=\"" + fixed(axis_y + 14.0) +
           "\" font-size=\"11\" text-anchor=\"end\">" + short_number(top_value) + "</text>";
    svg += "<text x=\"" + fixed(left + plot_w / 2) + "\" y=\"" + fixed(axis_y + 26.0) +
           "\" font-size=\"11\" text-anchor=\"middle\">" + label + "</text>";
    svg += "<text x=\"" + fixed(left - 4.0) + "\" y=\"18\" font-size=\"11\" text-anchor=\"end\">" +
           std::to_string(most) + "</text>";
    svg += "</svg>";
    return svg;
}

std::string error_curve_svg(std::span<const LodPoint> lods)
{
    constexpr double width = 140.0;
    constexpr double height = 48.0;
    constexpr double pad = 5.0;
    std::vector<std::pair<double, double>> hausdorff;
    std::vector<std::pair<double, double>> rms;
    double low_v = INFINITY;
    double high_v = -INFINITY;
    double high_e = 0.0;
    for (const LodPoint& lod : lods)
    {
        if (!(lod.vertices > 0.0))
        {
            continue;
        }
        const double x = std::log10(lod.vertices);
        low_v = std::min(low_v, x);
        high_v = std::max(high_v, x);
        if (std::isfinite(lod.hausdorff))
        {
            hausdorff.emplace_back(x, lod.hausdorff);
            high_e = std::max(high_e, lod.hausdorff);
        }
        if (std::isfinite(lod.rms))
        {
            rms.emplace_back(x, lod.rms);
            high_e = std::max(high_e, lod.rms);
        }
    }
    if (hausdorff.empty() && rms.empty())
    {
        return "&ndash;";
    }
    const double span_v = high_v > low_v ? high_v - low_v : 1.0;
    const double span_e = high_e > 0.0 ? high_e : 1.0;
    const auto polyline = [&](std::vector<std::pair<double, double>> points, const char* colour)
    {
        std::sort(points.begin(), points.end());
        std::string out = "<polyline fill=\"none\" stroke=\"" + std::string(colour) +
                          "\" stroke-width=\"1.5\" points=\"";
        std::string dots;
        for (const auto& [x, e] : points)
        {
            const double px = pad + (width - 2 * pad) * (x - low_v) / span_v;
            const double py = height - pad - (height - 2 * pad) * e / span_e;
            out += fixed(px) + "," + fixed(py) + " ";
            dots += "<circle cx=\"" + fixed(px) + "\" cy=\"" + fixed(py) + "\" r=\"2\" fill=\"" +
                    colour + "\"/>";
        }
        return out + "\"/>" + dots;
    };
    std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed(width, 0) +
                      "\" height=\"" + fixed(height, 0) +
                      "\" role=\"img\"><title>Hausdorff (blue) and RMS (orange) error vs vertices "
                      "(log); top = " +
                      short_number(high_e) + " m</title>";
    svg += "<rect width=\"100%\" height=\"100%\" fill=\"#fafafa\"/>";
    if (!hausdorff.empty())
    {
        svg += polyline(hausdorff, "#2a62a8");
    }
    if (!rms.empty())
    {
        svg += polyline(rms, "#d9822b");
    }
    svg += "</svg>";
    return svg;
}

std::string top_view_svg(const Mesh& mesh)
{
    constexpr double size = 120.0;
    constexpr double pad = 4.0;
    constexpr std::size_t max_faces = 5000;
    if (mesh.n_faces() == 0 || mesh.n_faces() > max_faces)
    {
        return mesh.n_faces() == 0 ? "&ndash;" : "too many faces to draw";
    }
    const BoundingBox box = bounding_box(mesh);
    const double extent = std::max({box.max[0] - box.min[0], box.max[1] - box.min[1], 1e-9});
    const double scale = (size - 2 * pad) / extent;
    struct Drawn
    {
        double top;
        int face;
        std::string polygon;
    };
    std::vector<Drawn> faces;
    for (const auto face : mesh.faces())
    {
        std::string points;
        double top = -INFINITY;
        std::array<Vec3d, 3> corner;
        int k = 0;
        for (const auto v : mesh.fv_range(face))
        {
            const Vec3d& p = mesh.point(v);
            corner[static_cast<std::size_t>(k++)] = p;
            top = std::max(top, p[2]);
            points += fixed(pad + (p[0] - box.min[0]) * scale) + "," +
                      fixed(size - pad - (p[1] - box.min[1]) * scale) + " ";
        }
        const Vec3d normal = OpenMesh::cross(corner[1] - corner[0], corner[2] - corner[0]);
        const double length = normal.norm();
        const double up = length > 0.0 ? normal[2] / length : 0.0;
        if (up <= 0.05)
        {
            continue;  // walls and undersides are invisible from above
        }
        // Steeper faces darker, so roof shapes read without lighting.
        const int shade = static_cast<int>(120.0 + 110.0 * up);
        faces.push_back({top, face.idx(),
                         "<polygon points=\"" + points + "\" fill=\"rgb(" + std::to_string(shade) +
                             "," + std::to_string(shade * 3 / 4) + "," +
                             std::to_string(shade * 2 / 3) + ")\" stroke=\"#555\" " +
                             "stroke-width=\"0.3\"/>"});
    }
    std::sort(faces.begin(), faces.end(),
              [](const Drawn& a, const Drawn& b)
              { return a.top != b.top ? a.top < b.top : a.face < b.face; });
    std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed(size, 0) +
                      "\" height=\"" + fixed(size, 0) + "\" role=\"img\"><title>top view, " +
                      short_number(box.max[0] - box.min[0]) + " x " +
                      short_number(box.max[1] - box.min[1]) + " m</title>";
    for (const Drawn& drawn : faces)
    {
        svg += drawn.polygon;
    }
    svg += "</svg>";
    return svg;
}

}  // namespace citylod::scheduler::detail

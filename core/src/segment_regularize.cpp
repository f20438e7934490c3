// Plane regularization: snapping the least-squares planes of segment() to vertical, horizontal and
// the building's main azimuth where the data cannot tell them apart (ours, not in the paper; see
// docs/segment.md, "Plane regularization").
//
// A plane fitted to N points with position noise sigma has, in an in-plane direction w, a normal
// standard error of sigma / sqrt(N w^T C w) radians (C the covariance of the points about their
// centroid: the normal tilts towards w when the points at +w and -w move apart along the normal).
// A plane is moved onto a regular direction t only when the angle to t is within k of those
// standard errors, taken in the direction in which the normal would move (the Mahalanobis distance
// of the normal's deviation). A big, well-measured plane therefore keeps a real lean of a degree or
// two, while a dormer cheek of 30 vertices, whose normal the noise leaves uncertain by several
// degrees, gets the regular direction.
//
// k is a confidence level in Gaussian sigmas. Vertical and azimuth fix one parameter of the
// normal, whose distance then follows |N(0,1)|; horizontal fixes both tilt components, and a
// distance in two parameters follows a Rayleigh law, which exceeds 3 four times as often (1.1 %
// against 0.27 %: on the 20 % dormer house a truly flat dormer top came out 3.3 standard errors
// off). Horizontal is therefore tested at the chi-square(2) quantile of the same confidence (3.44
// for k = 3).
//
// The evidence is taken from the region's interior: the vertices of its faces that touch no other
// region. Along a crease the filter rounds the surface and a row of the neighbour's faces often
// lands in the region (on the 20 % dormer house, 14 roof faces in a 96-face dormer front, which
// tilt its plane by 2.4 deg, four standard errors); they say nothing about the plane's own
// direction. The test fits the interior vertices (an unweighted least-squares plane, for which the
// formula above is exact); the region's own least-squares plane is kept when it is not snapped.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "detail/segment_internal.h"

namespace citylod::detail
{
namespace
{

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// Without vertical walls, the main azimuth comes from every plane that leans at least this much:
// flatter planes have no reliable azimuth.
constexpr double kAzimuthFallbackMinSine = 0.17364817766693033;  // sin(10 deg)
// A horizontal component below this is round-off of a horizontal normal: it has no azimuth.
constexpr double kNoHorizontalPart = 1e-12;

double angle_between(const Vec3d& a, const Vec3d& b)
{
    return std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b));
}

double quadratic_form(const Matrix3& m, const Vec3d& w)
{
    double sum = 0.0;
    for (std::size_t i = 0; i < 3; ++i)
    {
        for (std::size_t j = 0; j < 3; ++j)
        {
            sum += w[i] * m[i][j] * w[j];
        }
    }
    return sum;
}

Vec3d horizontal_part(const Vec3d& n)
{
    return Vec3d(n[0], n[1], 0.0);
}

// The evidence of one region: the least-squares plane of its interior vertices.
struct Sample
{
    Matrix3 covariance{};  // of the sample vertices about their mean
    std::size_t vertices = 0;
    Vec3d normal{0.0, 0.0, 0.0};  // oriented like the region's plane
    double rms_m = 0.0;           // of the vertices to their plane
    bool valid = false;           // false: the vertices span no plane
};

// The distance in standard errors that a deviation in two parameters stays within with the same
// probability as one parameter within \p sigmas: the chi-square(2) quantile
// sqrt(-2 ln(1 - confidence)), confidence = erf(sigmas / sqrt 2).
double snap_two_parameter_sigmas(double sigmas)
{
    const double tail = std::erfc(sigmas / std::numbers::sqrt2);
    if (tail > 0.0)
    {
        return std::sqrt(-2.0 * std::log(tail));
    }
    // Underflow (sigmas > 26): erfc(x) ~ exp(-x^2) / (x sqrt(pi)).
    return std::sqrt(sigmas * sigmas + 2.0 * std::log(sigmas * std::sqrt(0.5 * std::numbers::pi)));
}

// How many parameters of the normal a snap fixes: its statistic has that many degrees of freedom.
enum class SnapDegreesOfFreedom
{
    one,  // vertical (the z component), azimuth (the turn about z)
    two,  // horizontal (both tilt components)
};

// The statistical test of the file comment: may the sample's normal be replaced by the unit
// direction \p target?
class SnapTest
{
public:
    explicit SnapTest(const RegularizeSettings& settings)
        : sigmas_(settings.sigmas),
          two_parameter_sigmas_(snap_two_parameter_sigmas(settings.sigmas)),
          max_rad_(settings.max_deg * kRadPerDeg),
          noise_m_(settings.position_noise_m)
    {
    }

    [[nodiscard]] bool accepts(const Sample& sample, const Vec3d& target,
                               SnapDegreesOfFreedom constrained) const
    {
        const Vec3d& n = sample.normal;
        const double delta = angle_between(n, target);
        if (!(delta <= max_rad_))
        {
            return false;
        }
        Vec3d towards = target - n;
        towards -= OpenMesh::dot(towards, n) * n;
        const double length = towards.norm();
        if (!(length > 0.0))
        {
            return true;  // target equals n to round-off
        }
        const double spread_m2 = quadratic_form(sample.covariance, towards / length) *
                                 static_cast<double>(sample.vertices);
        if (!(spread_m2 > 0.0))
        {
            return true;  // no extent in that direction: the data say nothing about the tilt
        }
        const double sigma = std::max(noise_m_, sample.rms_m);
        const double k = constrained == SnapDegreesOfFreedom::two ? two_parameter_sigmas_ : sigmas_;
        return delta <= k * sigma / std::sqrt(spread_m2);
    }

private:
    double sigmas_;
    double two_parameter_sigmas_;
    double max_rad_;
    double noise_m_;
};

// Per region: the sample (interior vertices, or all of its vertices when the interior spans no
// plane) and the area covariance of all its faces (for the RMS of a snapped plane). Faces are
// bucketed by region and vertices stamped per region and pass, so the whole is O(F).
void collect_samples(const Mesh& mesh, const FaceTopology& faces,
                     std::span<const std::int32_t> region, std::span<const Region> regions,
                     std::vector<Sample>& samples, std::vector<Matrix3>& area_covariance)
{
    const std::size_t n = regions.size();
    const Vec3d* points = mesh.points();
    // Vertices on a region border (or on the mesh border) do not count as interior.
    std::vector<std::uint8_t> border(mesh.n_vertices(), 0);
    for (std::size_t f = 0; f < region.size(); ++f)
    {
        if (region[f] < 0)
        {
            continue;
        }
        for (std::size_t k = 0; k < 3; ++k)
        {
            const std::int32_t g = faces.neighbours[f][k];
            if (g < 0 || region[static_cast<std::size_t>(g)] != region[f])
            {
                border[faces.corners[f][k]] = 1;
                border[faces.corners[f][(k + 1) % 3]] = 1;
            }
        }
    }
    const RegionFaces grouped = group_faces(region, static_cast<std::int32_t>(n));
    std::vector<Vec3d> centroids(n);
    for (std::size_t r = 0; r < n; ++r)
    {
        centroids[r] = regions[r].centroid;
    }
    const std::vector<AreaMoments> moments = region_moments(mesh, faces, grouped, centroids);

    std::vector<std::size_t> stamp(mesh.n_vertices(), 0);
    std::size_t pass = 0;
    samples.assign(n, Sample{});
    area_covariance.assign(n, Matrix3{});
    for (std::size_t r = 0; r < n; ++r)
    {
        const Vec3d& centre = centroids[r];
        const std::span<const std::uint32_t> region_faces =
            grouped.of(static_cast<std::int32_t>(r));
        area_covariance[r] = moments[r].covariance();

        for (const bool interior_only : {true, false})
        {
            ++pass;
            Vec3d sum(0.0, 0.0, 0.0);
            std::array<double, 6> second{};
            std::size_t count = 0;
            for (const std::uint32_t f : region_faces)
            {
                const auto& c = faces.corners[f];
                if (interior_only && (border[c[0]] | border[c[1]] | border[c[2]]) != 0)
                {
                    continue;
                }
                for (const std::uint32_t v : c)
                {
                    if (stamp[v] == pass)
                    {
                        continue;
                    }
                    stamp[v] = pass;
                    const Vec3d d = points[v] - centre;
                    sum += d;
                    second[0] += d[0] * d[0];
                    second[1] += d[0] * d[1];
                    second[2] += d[0] * d[2];
                    second[3] += d[1] * d[1];
                    second[4] += d[1] * d[2];
                    second[5] += d[2] * d[2];
                    ++count;
                }
            }
            if (count < 3)
            {
                continue;
            }
            const double inv = 1.0 / static_cast<double>(count);
            const Vec3d mean = sum * inv;
            Matrix3 cov{};
            cov[0][0] = second[0] * inv - mean[0] * mean[0];
            cov[0][1] = second[1] * inv - mean[0] * mean[1];
            cov[0][2] = second[2] * inv - mean[0] * mean[2];
            cov[1][1] = second[3] * inv - mean[1] * mean[1];
            cov[1][2] = second[4] * inv - mean[1] * mean[2];
            cov[2][2] = second[5] * inv - mean[2] * mean[2];
            cov[1][0] = cov[0][1];
            cov[2][0] = cov[0][2];
            cov[2][1] = cov[1][2];
            const Eigen3 eigen = symmetric_eigen(cov);
            if (!(eigen.values[1] > 0.0))
            {
                continue;  // collinear: no plane
            }
            Sample& sample = samples[r];
            sample.covariance = cov;
            sample.vertices = count;
            sample.normal = eigen.vectors[0];
            if (OpenMesh::dot(sample.normal, regions[r].plane.normal) < 0.0)
            {
                sample.normal = -sample.normal;
            }
            sample.rms_m = std::sqrt(std::max(eigen.values[0], 0.0));
            sample.valid = true;
            break;
        }
    }
}

// Circular mean of 4 theta (theta the azimuth of the horizontal part of the normal), area-weighted,
// over the planes \p use selects; the quadrupled angle makes walls at right angles agree.
// \return false when no plane is selected or their directions cancel out.
template <class Select>
bool main_azimuth(std::span<const Region> regions, Select use, double& theta0)
{
    double c = 0.0;
    double s = 0.0;
    double weight = 0.0;
    for (const Region& region : regions)
    {
        if (!use(region))
        {
            continue;
        }
        const Vec3d& n = region.plane.normal;
        const double theta = std::atan2(n[1], n[0]);
        c += region.area_m2 * std::cos(4.0 * theta);
        s += region.area_m2 * std::sin(4.0 * theta);
        weight += region.area_m2;
    }
    if (!(weight > 0.0) || !(std::hypot(c, s) > 1e-9 * weight))
    {
        return false;
    }
    const double quarter = 0.5 * std::numbers::pi;
    theta0 = std::atan2(s, c) / 4.0;
    theta0 -= quarter * std::floor(theta0 / quarter);  // [0, 90 deg)
    if (theta0 >= quarter)
    {
        theta0 = 0.0;
    }
    return true;
}

// \p n turned about z so that its horizontal part points at azimuth \p target; the tilt is kept.
Vec3d turned_to(const Vec3d& n, double target)
{
    const double length = horizontal_part(n).norm();
    Vec3d turned(length * std::cos(target), length * std::sin(target), n[2]);
    return turned / turned.norm();
}

double nearest_main_direction(double theta, double theta0)
{
    const double quarter = 0.5 * std::numbers::pi;
    return theta0 + quarter * std::round((theta - theta0) / quarter);
}

}  // namespace

RegularizeCounts regularize_planes(const Mesh& mesh, const FaceTopology& faces,
                                   std::span<const std::int32_t> region,
                                   const RegularizeSettings& settings, std::span<Region> regions)
{
    RegularizeCounts counts;
    std::vector<Sample> samples;
    std::vector<Matrix3> area_covariance;
    collect_samples(mesh, faces, region, regions, samples, area_covariance);
    const SnapTest test(settings);
    std::vector<std::uint8_t> changed(regions.size(), 0);

    // (a) horizontal, else (b) vertical.
    for (std::size_t r = 0; r < regions.size(); ++r)
    {
        const Sample& sample = samples[r];
        if (!sample.valid)
        {
            continue;
        }
        Region& out = regions[r];
        const Vec3d up(0.0, 0.0, sample.normal[2] >= 0.0 ? 1.0 : -1.0);
        if (test.accepts(sample, up, SnapDegreesOfFreedom::two))
        {
            out.plane.normal = up;
            out.snapped_horizontal = true;
            changed[r] = 1;
            ++counts.horizontal;
            continue;
        }
        const Vec3d h = horizontal_part(sample.normal);
        const double length = h.norm();
        if (length > kNoHorizontalPart &&
            test.accepts(sample, h / length, SnapDegreesOfFreedom::one))
        {
            // The azimuth stays the least-squares plane's until (c).
            const Vec3d own = horizontal_part(out.plane.normal);
            if (own.norm() > kNoHorizontalPart)
            {
                out.plane.normal = own / own.norm();
                out.snapped_vertical = true;
                changed[r] = 1;
                ++counts.vertical;
            }
        }
    }

    // (c) azimuth: from the walls, or without walls from every clearly leaning plane.
    double theta0 = 0.0;
    const std::span<const Region> view(regions.data(), regions.size());
    bool found = main_azimuth(
        view, [](const Region& r) { return r.snapped_vertical; }, theta0);
    if (!found)
    {
        found = main_azimuth(
            view,
            [](const Region& r)
            { return horizontal_part(r.plane.normal).norm() > kAzimuthFallbackMinSine; },
            theta0);
    }
    if (found)
    {
        counts.main_azimuth_deg = theta0 / kRadPerDeg;
        for (std::size_t r = 0; r < regions.size(); ++r)
        {
            const Sample& sample = samples[r];
            Region& out = regions[r];
            Vec3d& n = out.plane.normal;
            if (!sample.valid || !(horizontal_part(n).norm() > kNoHorizontalPart) ||
                !(horizontal_part(sample.normal).norm() > kNoHorizontalPart))
            {
                continue;
            }
            // The test measures how far the data's normal turns; the plane keeps its own tilt
            // (vertical after (b)).
            const double data_theta = std::atan2(sample.normal[1], sample.normal[0]);
            const Vec3d data_turned =
                turned_to(sample.normal, nearest_main_direction(data_theta, theta0));
            if (test.accepts(sample, data_turned, SnapDegreesOfFreedom::one))
            {
                // To the direction the test accepted (the plane's own nearest one could be the
                // other side of a 45-degree split when plane and interior disagree).
                n = turned_to(n, nearest_main_direction(data_theta, theta0));
                out.snapped_azimuth = true;
                changed[r] = 1;
                ++counts.azimuth;
            }
        }
    }

    // The least-squares offset for a fixed normal passes through the area centroid; the RMS is
    // then the spread of the faces along the new normal.
    for (std::size_t r = 0; r < regions.size(); ++r)
    {
        if (changed[r] == 0)
        {
            continue;
        }
        Region& out = regions[r];
        out.plane.d = -OpenMesh::dot(out.plane.normal, out.centroid);
        out.rms_m = std::sqrt(std::max(quadratic_form(area_covariance[r], out.plane.normal), 0.0));
    }
    return counts;
}

}  // namespace citylod::detail

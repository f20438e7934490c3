#include "citylod/tiler/components.h"

#include <gtest/gtest.h>

#include "citylod/synth/building.h"

namespace citylod::tiler
{
namespace
{

Mesh two_houses_apart()
{
    const Mesh a = synth::make_building({.shape = synth::Shape::gable, .edge_length_m = 1.5}).clean;
    const Mesh b = synth::make_building({.shape = synth::Shape::flat, .edge_length_m = 1.5}).clean;
    Mesh both = a;
    std::vector<VertexHandle> map;
    for (auto v : b.vertices())
    {
        map.push_back(both.add_vertex(b.point(v) + Vec3d(30, 0, 0)));
    }
    for (auto f : b.faces())
    {
        std::vector<VertexHandle> corners;
        for (auto v : b.fv_range(f))
        {
            corners.push_back(map[static_cast<std::size_t>(v.idx())]);
        }
        both.add_face(corners);
    }
    set_mesh_origin(both, Vec3d(85000, 447000, 0));
    return both;
}

TEST(Components, SplitsSeparateBuildingsAndLosesNoFace)
{
    const Mesh city = two_houses_apart();
    int count = 0;
    const std::vector<int> component = face_components(city, count);
    EXPECT_EQ(count, 2);
    EXPECT_EQ(component.front(), 0);  // numbered by lowest face index
    const std::vector<Mesh> parts = split_components(city);
    ASSERT_EQ(parts.size(), 2U);
    EXPECT_EQ(parts[0].n_faces() + parts[1].n_faces(), city.n_faces());
    EXPECT_EQ(parts[0].n_vertices() + parts[1].n_vertices(), city.n_vertices());
    EXPECT_NEAR(surface_area(parts[0]) + surface_area(parts[1]), surface_area(city),
                1e-9 * surface_area(city));
    for (const Mesh& part : parts)
    {
        EXPECT_EQ(mesh_origin(part), mesh_origin(city));
        int inner = 0;
        (void)face_components(part, inner);
        EXPECT_EQ(inner, 1);
    }
}

}  // namespace
}  // namespace citylod::tiler

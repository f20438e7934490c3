#include "citylod/tiler/components.h"

#include <numeric>

namespace citylod::tiler
{

std::vector<int> face_components(const Mesh& mesh, int& component_count)
{
    std::vector<int> component(mesh.n_faces(), -1);
    std::vector<FaceHandle> stack;
    component_count = 0;
    for (auto seed : mesh.faces())
    {
        if (component[seed.idx()] >= 0)
        {
            continue;
        }
        const int id = component_count++;
        component[seed.idx()] = id;
        stack.push_back(seed);
        while (!stack.empty())
        {
            const FaceHandle f = stack.back();
            stack.pop_back();
            for (auto v : mesh.fv_range(f))
            {
                for (auto g : mesh.vf_range(v))
                {
                    if (component[g.idx()] < 0)
                    {
                        component[g.idx()] = id;
                        stack.push_back(g);
                    }
                }
            }
        }
    }
    return component;
}

std::vector<Mesh> split_components(const Mesh& mesh)
{
    int count = 0;
    const std::vector<int> component = face_components(mesh, count);
    std::vector<Mesh> parts(static_cast<std::size_t>(count));
    std::vector<VertexHandle> remap(mesh.n_vertices());
    const Vec3d origin = mesh_origin(mesh);
    for (int c = 0; c < count; ++c)
    {
        Mesh& part = parts[static_cast<std::size_t>(c)];
        set_mesh_origin(part, origin);
        std::fill(remap.begin(), remap.end(), VertexHandle());
        for (auto f : mesh.faces())
        {
            if (component[f.idx()] != c)
            {
                continue;
            }
            std::array<VertexHandle, 3> corners;
            int k = 0;
            for (auto v : mesh.fv_range(f))
            {
                VertexHandle& mapped = remap[static_cast<std::size_t>(v.idx())];
                if (!mapped.is_valid())
                {
                    mapped = part.add_vertex(mesh.point(v));
                }
                corners[static_cast<std::size_t>(k++)] = mapped;
            }
            part.add_face(corners[0], corners[1], corners[2]);
        }
    }
    return parts;
}

}  // namespace citylod::tiler

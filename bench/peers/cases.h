#pragma once
//! \file cases.h
//! The inputs of the peer benchmark: seeded synthetic buildings with their clean truth and truth
//! planes, the paper's noisy torus, and the real meshes (no truth: error vs input only).

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/synth/building.h"

namespace citylod::peers
{

struct BenchCase
{
    std::string name;    //!< e.g. "gable", "torus", "b9_mesh"
    double noise = 0.0;  //!< fraction of the mean edge length (synthetic only)
    Mesh input;          //!< what every method simplifies
    std::optional<Mesh> truth;
    std::vector<synth::TruthPlane> planes;
    //! Vertex budgets, each with its label ("2x planes", "50 vertices", "5%").
    std::vector<std::pair<std::string, std::size_t>> budgets;
};

struct CaseOptions
{
    std::vector<std::string> shapes{"flat", "gable", "hip", "l_shape", "dormers", "tower", "block"};
    std::vector<double> noise_levels{0.0, 0.1, 0.2, 0.3, 0.4};
    double edge_length_m = 0.4;
    std::uint64_t seed = 1;
    std::filesystem::path real_mesh_dir;  //!< ../shared/data/a_real_meshes; empty to skip
};

[[nodiscard]] std::vector<BenchCase> synthetic_cases(const CaseOptions& options);
[[nodiscard]] BenchCase torus_case(std::uint64_t seed);
[[nodiscard]] std::vector<BenchCase> real_cases(const std::filesystem::path& dir);

//! Budgets of the error-vs-size curve (Fig. 11 style): multiples of the planes, or of a floor.
[[nodiscard]] std::vector<std::pair<std::string, std::size_t>> curve_budgets(std::size_t planes,
                                                                             std::size_t vertices);

}  // namespace citylod::peers

#pragma once
//! \file random.h
//! A small portable RNG: std::normal_distribution differs between standard libraries, and generated
//! test data must be the same on every machine.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace citylod::synth
{

class Random
{
public:
    explicit Random(std::uint64_t seed) : state_(seed) {}

    // splitmix64 (Vigna): full period, good enough for test data.
    std::uint64_t next()
    {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }

    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

    // Standard normal by Box-Muller (one value per call; the second is dropped for simplicity).
    double gaussian()
    {
        const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
        const double u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    }

private:
    std::uint64_t state_;
};

}  // namespace citylod::synth

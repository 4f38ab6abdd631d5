#pragma once
// Random numbers for the simulator. std::mt19937_64's output is fixed by the standard but the std::*_distribution
// algorithms are not (libstdc++ and libc++ differ), so the distributions are ours: a seed gives the same draws with
// any standard library.

#include <array>
#include <cmath>
#include <cstdint>
#include <random>

namespace ergbd::sim {

/// SplitMix64 (Steele, Lea and Flood): a tiny engine for a short stream keyed by a hash, such as one event's draws.
class SplitMix64 {
public:
    using result_type = std::uint64_t;
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
    std::uint64_t operator()() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }

private:
    std::uint64_t state_;
};

/// The 128-layer ziggurat of the standard normal (Marsaglia and Tsang, in Doornik's form).
struct Ziggurat {
    static constexpr double kTailStart = 3.442619855899;       // where the base layer's tail begins
    static constexpr double kLayerArea = 9.91256303526217e-3;  // the area of each of the 128 layers
    std::array<double, 129> x{};                               // layer edges, x[1] = kTailStart down to x[128] = 0
    std::array<double, 128> ratio{};  // x[i + 1] / x[i]: below it, a draw is inside the layer's core

    static const Ziggurat& get() {
        static const Ziggurat z = [] {
            Ziggurat t;
            double f = std::exp(-0.5 * kTailStart * kTailStart);
            t.x[0] = kLayerArea / f;
            t.x[1] = kTailStart;
            for (std::size_t i = 2; i < 128; ++i) {
                t.x[i] = std::sqrt(-2 * std::log(kLayerArea / t.x[i - 1] + f));
                f = std::exp(-0.5 * t.x[i] * t.x[i]);
            }
            t.x[128] = 0;
            for (std::size_t i = 0; i < 128; ++i) t.ratio[i] = t.x[i + 1] / t.x[i];
            return t;
        }();
        return z;
    }
    /// The draw of 99% of cases from 64 random bits, in one step: false if those bits need the slow path.
    bool fast(std::uint64_t bits, double& out) const {
        const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;
        const auto i = static_cast<std::size_t>(bits & 0x7F);  // the layer, from bits u does not use
        if (std::abs(u) >= ratio[i]) return false;
        out = u * x[i];
        return true;
    }
};

template <class Engine>
class BasicRandom {
public:
    explicit BasicRandom(std::uint64_t seed) : engine_(seed) {}

    /// Uniform in [0, 1), 53 bits.
    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    /// Uniform integer in [0, n), n > 0 (multiply-shift: bias below 2^-32 for n < 2^32).
    std::uint32_t below(std::uint32_t n) {
        return static_cast<std::uint32_t>(((engine_() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
    }
    /// Exponential with mean 1.
    double exponential() { return -std::log1p(-uniform()); }
    /// Standard normal, by the ziggurat method (Marsaglia and Tsang, in Doornik's 128-layer form): exact, and one
    /// draw from the engine in 99% of calls.
    double gaussian() {
        const Ziggurat& z = Ziggurat::get();
        while (true) {
            const std::uint64_t bits = engine_();
            double fast = 0;
            if (z.fast(bits, fast)) return fast;
            const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;
            const auto i = static_cast<std::size_t>(bits & 0x7F);
            if (i == 0) return tail(u < 0);
            const double x = u * z.x[i];
            const double f0 = std::exp(-0.5 * (z.x[i] * z.x[i] - x * x));
            const double f1 = std::exp(-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x));
            if (f1 + uniform() * (f0 - f1) < 1.0) return x;
        }
    }

private:
    // Beyond kTailStart: Marsaglia's exact method for the normal tail.
    double tail(bool negative) {
        double x = 0;
        double y = 0;
        do {
            x = std::log1p(-uniform()) / Ziggurat::kTailStart;
            y = std::log1p(-uniform());
        } while (-2 * y < x * x);
        return negative ? x - Ziggurat::kTailStart : Ziggurat::kTailStart - x;
    }

    Engine engine_;
};

using Random = BasicRandom<std::mt19937_64>;
/// Draws that depend on a key alone (a seed, a pixel, an event count), not on the order of all the draws before.
using KeyedRandom = BasicRandom<SplitMix64>;

}  // namespace ergbd::sim

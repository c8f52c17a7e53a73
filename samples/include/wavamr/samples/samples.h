#pragma once
/// @file samples.h
/// Sample fields: a hydrogen orbital, a Rayleigh-Benard-like convection field,
/// and simple analytic fields for tests (gaussian, ramp, step).
///
/// Every generator fills a Volume (x fastest) in parallel, point by point, so
/// the result is the same whatever the thread count. Sizes are per axis
/// (x, y, z); an axis of size 1 gives 2-D or 1-D samples. Spacing is the same
/// on every axis.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wavamr/wavelet/volume.h"

namespace wavamr::samples {

/// One entry of the sample catalogue.
struct SampleInfo {
    std::string name;         ///< as given to `wavamr sample NAME`
    std::string description;  ///< one line
};
/// The samples this module makes, in the order `wavamr sample --help` lists them.
const std::vector<SampleInfo>& sampleCatalogue();

/// A sample defined at every point of space, with the grid it is sampled on:
/// what the top-down sampler (samples/topdown.h) evaluates point by point, and
/// what the dense generators below fill a Volume with.
struct AnalyticSample {
    std::string name = "u";                           ///< field (array) name
    std::array<int, 3> dims{1, 1, 1};                 ///< grid points per axis (x, y, z)
    std::array<double, 3> origin{0, 0, 0};            ///< world position of grid point (0, 0, 0)
    std::array<double, 3> spacing{1, 1, 1};           ///< world distance between grid points
    std::array<bool, 3> periodic{false, false, false};///< axes on which the field repeats after dims[a] points
    /// Value at a world point (x, y, z); defined everywhere, also past the grid.
    std::function<double(double, double, double)> value;

    /// Value at grid index (i, j, k), any integers (past the grid too): at world
    /// origin + index * spacing, the same expression the dense generators use, so
    /// at(i, j, k) equals their volume's sample bit for bit.
    double at(std::int64_t i, std::int64_t j, std::int64_t k) const {
        return value(origin[0] + double(i) * spacing[0], origin[1] + double(j) * spacing[1], origin[2] + double(k) * spacing[2]);
    }
};

/// The dense volume of a sample: at(i, j, k) at every grid point, in parallel.
/// @throws InputError for a size out of 1..16384 or more than 4e9 points.
Volume sampleVolume(const AnalyticSample& sample);

/// The analytic sample of a catalogue name with its default options (hydrogen
/// 4,2,0; convection seed 1, periodic; gaussian width 0.15).
/// @throws InputError for an unknown name.
AnalyticSample analyticSample(const std::string& name, std::array<int, 3> dims);

// ---------------------------------------------------------------- hydrogen

/// Options of hydrogen().
struct HydrogenOptions {
    int n = 4;          ///< principal quantum number, >= 1. Default 4.
    int l = 2;          ///< orbital quantum number, 0 <= l < n. Default 2.
    int m = 0;          ///< magnetic quantum number, |m| <= l. Default 0.
    bool real = false;  ///< real orbital: sqrt(2) R Y cos(m phi) (m > 0) or sin(|m| phi) (m < 0),
                        ///< instead of |psi_nlm|^2 of the complex orbital, which does not depend on
                        ///< phi nor on the sign of m. Default false.
    double box = 0.0;   ///< edge of the cube, in Bohr radii, centred on the nucleus;
                        ///< <= 0 means defaultHydrogenBox(n). Default 0.
};

/// Default box edge for principal quantum number n: 5 n^2 + 10 Bohr radii
/// (the density beyond it integrates to less than 1e-3).
double defaultHydrogenBox(int n);

/// Radial function R_nl(r) of the hydrogen atom (atomic units, r in Bohr radii),
/// normalised so that the integral of R^2 r^2 dr over [0, inf) is 1.
/// @pre n >= 1, 0 <= l < n.
double hydrogenRadial(int n, int l, double r);

/// Electron density |psi|^2 (per cubic Bohr radius) at (x, y, z) in Bohr radii,
/// nucleus at the origin, z the quantisation axis.
/// @throws InputError for quantum numbers out of range.
double hydrogenDensity(const HydrogenOptions& options, double x, double y, double z);

/// |psi|^2 sampled on a cube of edge options.box centred on the nucleus:
/// spacing box / (max(dims) - 1), the nucleus at the centre of the grid.
/// Values in Bohr radii^-3; origin and spacing in Bohr radii.
/// @throws InputError for quantum numbers out of range or a zero-size axis.
Volume hydrogen(std::array<int, 3> dims, const HydrogenOptions& options = {});
/// The analytic sample behind hydrogen(): same grid, same values.
AnalyticSample hydrogenSample(std::array<int, 3> dims, const HydrogenOptions& options = {});

// ---------------------------------------------------------------- convection

/// Options of convection().
struct ConvectionOptions {
    std::uint64_t seed = 1;    ///< seeds plume positions and shapes. Default 1.
    bool periodic = true;      ///< periodic in x and y (the usual choice for convection cells);
                               ///< false gives a bounded box where plumes do not wrap. Default true.
    double edgeWidth = 1.0;    ///< tanh width of the boundary layers and plume surfaces, in grid
                               ///< spacings (so the layers sharpen as the grid refines). Default 1.0.
    double plumeDensity = 12.0; ///< plumes per unit wall area, on each wall. Default 12.
};

/// One plume of the convection model; lengths in units of the box height.
struct Plume {
    bool hot = true;                   ///< rises from the bottom (hot) or falls from the top (cold)
    std::array<double, 2> root{0, 0};  ///< (x, y) where it leaves its wall
    double headHeight = 0.5;           ///< distance from its wall to the centre of the head
    double stemRadius = 0.015;
    double headRadius = 0.06;          ///< horizontal radius of the mushroom cap
    double headHalfHeight = 0.03;      ///< vertical semi-axis of the cap
    double strength = 0.3;             ///< temperature excess over the interior at the root
    std::array<double, 2> meanderAmplitude{0, 0};  ///< sideways drift of the axis
    std::array<double, 2> meanderPhase{0, 0};
    double meanderWavelength = 0.5;
    double reach = 0.2;                ///< horizontal half-size of the box outside which it adds nothing
};

/// The plume field behind convection(): geometry and plumes.
struct ConvectionModel {
    std::array<int, 3> dims{1, 1, 1};
    double spacing = 1.0;                   ///< h = 1 / (dims[2] - 1): the box is one unit high
    std::array<double, 2> period{0, 0};     ///< periods in x and y (periodic), or the box size
    bool periodic = true;
    double width = 1.0;                     ///< tanh width in world units (edgeWidth * h)
    std::array<double, 4> interiorPhase{0, 0, 0, 0};  ///< of the weak large-scale interior mode
    std::vector<Plume> plumes;
};

/// Draws the plumes of a convection field (deterministic for a seed).
/// @throws InputError if dims[2] < 3, a size is not positive, or an option is out of range.
ConvectionModel convectionModel(std::array<int, 3> dims, const ConvectionOptions& options = {});

/// Temperature at world point @p p: 1 on the bottom wall (z = 0), 0 on the top
/// (z = 1), tanh boundary layers of width model.width at both walls, a
/// well-mixed interior near 0.5, hot plumes rising and cold ones falling, each
/// a stem that broadens at its foot and ends in a mushroom head (a cap with a
/// rolled rim). Values lie in [0, 1].
double convectionTemperature(const ConvectionModel& model, std::array<double, 3> p);

/// A Rayleigh-Benard-like temperature field (see convectionTemperature) on
/// dims points: origin 0, spacing 1 / (dims[2] - 1), z up. Periodic in x and y
/// means sample i sits at x = i h and the field repeats after dims[0] h.
/// @throws InputError as convectionModel().
Volume convection(std::array<int, 3> dims, const ConvectionOptions& options = {});
/// The analytic sample behind convection(): convectionTemperature on the same
/// grid (x and y periodic where options.periodic and the axis has more than one
/// point). sampleVolume() of it equals convection() bit for bit, which fills the
/// volume by a faster per-slice route.
AnalyticSample convectionSample(std::array<int, 3> dims, const ConvectionOptions& options = {});

// ---------------------------------------------------------------- analytic

/// exp(-|p - c|^2 / (2 width^2)) on the unit cube [0, 1]^3 (spacing 1/(max(dims)-1)),
/// c its centre. Default width 0.15.
Volume gaussian(std::array<int, 3> dims, double width = 0.15);
/// The analytic sample behind gaussian().
AnalyticSample gaussianSample(std::array<int, 3> dims, double width = 0.15);

/// The linear field u = x + 2 y + 3 z on the unit cube (spacing 1/(max(dims)-1)):
/// its wavelet details vanish for every order.
Volume ramp(std::array<int, 3> dims);
/// The analytic sample behind ramp().
AnalyticSample rampSample(std::array<int, 3> dims);

/// A discontinuity: u = 1 where x > x0, 0 elsewhere, on the unit cube
/// (spacing 1/(max(dims)-1)); x0 lies half-way between the two middle samples
/// of the x axis, so that no sample sits on the jump.
Volume step(std::array<int, 3> dims);
/// The analytic sample behind step().
AnalyticSample stepSample(std::array<int, 3> dims);

}  // namespace wavamr::samples

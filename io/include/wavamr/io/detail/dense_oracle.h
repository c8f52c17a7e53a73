#pragma once
/// @file dense_oracle.h
/// Test-only switch back to the exporters' old value path.
///
/// The Chombo, OpenVDB and HyperTreeGrid exporters evaluate only the values
/// they write (one sparse inverse over the listed fine points). While a
/// DenseExportOracle lives, exporters called on the same thread decode the
/// whole field on the padded fine grid instead (8 bytes per fine point, the
/// path before issue 11) and read the same points from it, with the same
/// arithmetic: tests compare the two files byte for byte. Not for production:
/// its memory follows the fine grid.

namespace wavamr::detail {

/// While an instance lives, this thread's exports use the dense decode.
class DenseExportOracle {
public:
    DenseExportOracle();
    ~DenseExportOracle();
    DenseExportOracle(const DenseExportOracle&) = delete;
    DenseExportOracle& operator=(const DenseExportOracle&) = delete;

private:
    bool previous_;
};

}  // namespace wavamr::detail

// Wavelet file version 3 (progressive by eps): the whole file reads as
// version 2 does; every prefix reads, bit for bit, as the oracle built from
// the encoder's details says; a reader at a larger eps reads fewer bytes of
// the file (counted by the reader and by the kernel); and the point-wise
// bound of docs/algorithms.md ("The constant") is checked against the
// worst fields we can build (details at the threshold with the signs of the
// wavelets at the point where their sum is largest).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "../../io/src/detail_code.h"
#include "sparse_field_util.h"
#include "wavamr/error.h"
#include "wavamr/io/error_bound.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/basis.h"
#include "wavamr/wavelet/sparse.h"
#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/transform.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {
fs::path tempDir() {
    fs::path d = fs::temp_directory_path() / ("wavamr_progressive_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

std::vector<double> featureGrid(std::array<int, 3> n) {
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const double X = double(i) / n[0], Y = double(j) / std::max(1, n[1] - 1), Z = double(k) / std::max(1, n[2] - 1);
                const double r2 = (X - 0.9) * (X - 0.9) + (Y - 0.85) * (Y - 0.85) + (Z - 0.1) * (Z - 0.1);
                v[t++] = std::exp(-r2 / 0.004) + 0.3 * std::cos(3 * X + 2 * Y) * (1 + Z);
            }
    return v;
}

WaveletField encodeFeature(std::array<int, 3> n, int order, bool periodic, double eps) {
    EncodeOptions opt;
    opt.order = order;
    opt.eps = eps;
    opt.periodic = {periodic, periodic, periodic};
    const std::vector<double> v = featureGrid(n);
    return encode(v.data(), n, opt);
}

void expectSameField(const WaveletField& g, const WaveletField& f) {
    EXPECT_EQ(g.coarse, f.coarse);
    EXPECT_EQ(g.index, f.index);
    EXPECT_EQ(g.value, f.value);
    EXPECT_EQ(g.groupOffset, f.groupOffset);
    EXPECT_EQ(g.eps, f.eps);
    EXPECT_EQ(g.normValue, f.normValue);
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
    EXPECT_EQ(a.size(), b.size());
    double m = 0;
    for (std::size_t t = 0; t < a.size() && t < b.size(); ++t) m = std::max(m, std::abs(a[t] - b[t]));
    return m;
}

/// The oracle of a prefix read at eps E (written from the definition, not from
/// the segments): the encoder's details with |d| > E·||u||, quantised with the
/// file's step q (coarse values with coarseStep(q)), those that round to 0 left
/// out, the set closed under the stencils with zeros.
WaveletField prefixOracle(const WaveletField& f, double E, double q) {
    WaveletField s = f;
    s.eps = E;
    s.index.clear();
    s.value.clear();
    const double cut = E * f.normValue;
    const int groups = (f.grid.maxLevel() + 1) * 8;
    s.groupOffset.assign(std::size_t(groups + 1), 0);
    for (int gi = 0; gi < groups; ++gi) {
        for (std::int64_t t = f.groupOffset[std::size_t(gi)]; t < f.groupOffset[std::size_t(gi + 1)]; ++t) {
            const double d = f.value[std::size_t(t)];
            const bool in = E > f.eps ? std::abs(d) > cut : true;
            const double v = q > 0 ? double(std::llround(d / q)) * q : d;
            if (in && v != 0) {
                s.index.push_back(f.index[std::size_t(t)]);
                s.value.push_back(v);
            }
        }
        s.groupOffset[std::size_t(gi + 1)] = std::int64_t(s.index.size());
    }
    if (q > 0)
        for (double& c : s.coarse) c = double(std::llround(c / code::coarseStep(q))) * code::coarseStep(q);
    std::vector<std::int64_t> offsets;
    std::vector<std::uint64_t> all = sortToFieldOrder(f.grid, closeUnderStencils(f.grid, s.index), offsets);
    std::vector<double> values(all.size(), 0.0);
    for (int gi = 0; gi < groups; ++gi) {
        std::int64_t t = s.groupOffset[std::size_t(gi)];
        for (std::int64_t u = offsets[std::size_t(gi)]; u < offsets[std::size_t(gi + 1)] && t < s.groupOffset[std::size_t(gi + 1)]; ++u)
            if (all[std::size_t(u)] == s.index[std::size_t(t)]) values[std::size_t(u)] = s.value[std::size_t(t++)];
    }
    s.index = std::move(all);
    s.value = std::move(values);
    s.groupOffset = std::move(offsets);
    return s;
}

/// Bytes this process has read through read(2)/pread(2) so far (/proc/self/io rchar).
std::int64_t bytesReadByProcess() {
    std::ifstream in("/proc/self/io");
    std::string key;
    std::int64_t v = 0;
    while (in >> key >> v)
        if (key == "rchar:") return v;
    return -1;
}

WaveletFileOptions progressive(double theta) {
    WaveletFileOptions o;
    o.version = 3;
    o.quantisation = theta;
    return o;
}
}  // namespace

// The whole file: what version 2 gives (codedField), quantised or not.
TEST(Progressive, WholeFileReadsAsVersion2) {
    const fs::path dir = tempDir();
    const std::string v2 = (dir / "v2.wlt.h5").string(), v3 = (dir / "v3.wlt.h5").string();
    for (int order : {2, 4, 6})
        for (auto n : {std::array<int, 3>{33, 20, 17}, std::array<int, 3>{37, 29, 31}, std::array<int, 3>{40, 24, 1}})
            for (bool periodic : {false, true})
                for (double theta : {0.0, 0.5, 2.0}) {
                    if (periodic && n[0] == 37) continue;
                    SCOPED_TRACE(std::to_string(order) + " " + std::to_string(n[0]) + " p" + std::to_string(periodic) + " theta " +
                                 std::to_string(theta));
                    const WaveletField f = encodeFeature(n, order, periodic, 1e-3);
                    WaveletFileOptions o = progressive(theta);
                    writeWaveletFile(v3, f, o);
                    EXPECT_EQ(waveletFileSizes(v3).version, 3);
                    o.version = 2;
                    writeWaveletFile(v2, f, o);
                    const WaveletField a = readWaveletFile(v3);
                    expectSameField(a, readWaveletFile(v2));
                    expectSameField(a, codedField(f, o));
                    if (theta == 0) expectSameField(a, f);
                }
    fs::remove_all(dir);
}

// Every prefix: the field read equals the oracle bit for bit; the reader reads
// exactly the prefix's bytes of 'code', fewer for a larger eps; an eps between
// two prefixes' reads the shorter prefix whose eps is at most it.
TEST(Progressive, EveryPrefixIsTheOracleAndReadsItsBytesOnly) {
    const fs::path dir = tempDir();
    const std::string v3 = (dir / "v3.wlt.h5").string();
    for (int order : {2, 4, 6})
        for (auto n : {std::array<int, 3>{33, 20, 17}, std::array<int, 3>{37, 29, 31}, std::array<int, 3>{40, 24, 1}})
            for (bool periodic : {false, true}) {
                if (periodic && n[0] == 37) continue;
                // Odd periodic sizes get no levels: 32x20x16 for the periodic 3-D case.
                const std::array<int, 3> m = periodic && n[0] == 33 ? std::array<int, 3>{32, 20, 16} : n;
                for (double theta : {0.5, 0.0}) {
                    SCOPED_TRACE(std::to_string(order) + " " + std::to_string(m[0]) + " p" + std::to_string(periodic) + " theta " +
                                 std::to_string(theta));
                    const WaveletField f = encodeFeature(m, order, periodic, 1e-4);
                    WaveletFileOptions o = progressive(theta);
                    o.classStepLog2 = 1;  // classes a factor 2 apart: the most prefixes
                    writeWaveletFile(v3, f, o);
                    const double q = quantisationStep(f, o);
                    const WaveletFileSizes s = waveletFileSizes(v3);
                    ASSERT_GE(s.prefixes.size(), 3u);
                    EXPECT_EQ(s.prefixes.back().eps, f.eps);
                    std::int64_t prevBytes = -1;
                    for (std::size_t p = 0; p < s.prefixes.size(); ++p) {
                        const double E = s.prefixes[p].eps;
                        for (const double want : {E, p > 0 ? std::sqrt(E * s.prefixes[p - 1].eps) : 10 * E}) {
                            if (p > 0 && want == s.prefixes[p - 1].eps) continue;
                            WaveletReadStats st;
                            WaveletReadOptions ro;
                            ro.eps = want;
                            const WaveletField r = readWaveletFile(v3, ro, &st);
                            EXPECT_EQ(st.eps, E);
                            EXPECT_EQ(st.segmentsRead, int(p + 1));
                            EXPECT_EQ(st.codeBytesRead, s.prefixes[p].codeBytes);
                            expectSameField(r, p + 1 == s.prefixes.size() ? codedField(f, o) : prefixOracle(f, E, q));
                        }
                        EXPECT_GT(s.prefixes[p].codeBytes, prevBytes);
                        prevBytes = s.prefixes[p].codeBytes;
                    }
                }
            }
    fs::remove_all(dir);
}

// The bytes the kernel hands the process (rchar): a read at a larger eps takes
// the prefix and the header, not the rest. A noisy 65^3 field (hundreds of kB
// of code), read at its own eps, at a middle prefix and at the coarse one.
TEST(Progressive, AReaderAtALargerEpsReadsAPrefixOfTheFile) {
    const fs::path dir = tempDir();
    const std::string v3 = (dir / "noise.wlt.h5").string();
    const std::array<int, 3> n{65, 65, 65};
    std::vector<double> v = featureGrid(n);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0, 1e-2);
    for (double& x : v) x += noise(rng) * std::abs(x);
    EncodeOptions eo;
    eo.eps = 1e-4;
    const WaveletField f = encode(v.data(), n, eo);
    writeWaveletFile(v3, f, progressive(0.5));
    const WaveletFileSizes s = waveletFileSizes(v3);
    const std::int64_t total = s.prefixes.back().codeBytes;
    ASSERT_GT(total, 200000);
    auto readAt = [&](double eps, WaveletReadStats& st) {
        WaveletReadOptions ro;
        ro.eps = eps;
        const std::int64_t before = bytesReadByProcess();
        readWaveletFile(v3, ro, &st);
        return bytesReadByProcess() - before;
    };
    WaveletReadStats all, mid, top;
    const std::int64_t kAll = readAt(0, all), kMid = readAt(s.prefixes[s.prefixes.size() / 2].eps, mid), kTop = readAt(1e30, top);
    ASSERT_GE(kAll, 0) << "no /proc/self/io";
    EXPECT_EQ(all.codeBytesRead, total);
    EXPECT_EQ(top.segmentsRead, 1);
    EXPECT_GE(kAll, total);
    // Beyond its prefix a read takes the header and what HDF5's sieve buffer
    // rounds a small read of a contiguous dataset up to (64 KiB): never the
    // rest of 'code'.
    const std::int64_t header = s.headerBytes + 64 * 1024 + 4096;
    EXPECT_LE(kMid, mid.codeBytesRead + header);
    EXPECT_LE(kTop, top.codeBytesRead + header);
    EXPECT_LT(kTop, kAll / 4);
    std::cout << "[ bytes ] code " << total << "; read by the kernel: all " << kAll << ", eps " << mid.eps << ": " << kMid
              << " (prefix " << mid.codeBytesRead << "), coarse: " << kTop << " (prefix " << top.codeBytesRead << ")\n";
    fs::remove_all(dir);
}

// 2049^3 with a few hundred details: the progressive file and each prefix read
// follow the details (no array sized by the fine grid: this would not fit).
TEST(Progressive, LargeSparseFieldPrefixes) {
    const fs::path dir = tempDir();
    const std::string v3 = (dir / "big.wlt.h5").string();
    WaveletField f = sparsetest::spotField({2049, 2049, 2049}, 4, {1500, 700, 33}, 3, {false, false, false});
    f.eps = 1e-3;
    f.normValue = 1.5;
    ASSERT_GT(f.detailCount(), 100);
    const WaveletFileOptions o = progressive(0.5);
    writeWaveletFile(v3, f, o);
    expectSameField(readWaveletFile(v3), codedField(f, o));
    const WaveletFileSizes s = waveletFileSizes(v3);
    for (const auto& p : s.prefixes) {
        WaveletReadOptions ro;
        ro.eps = p.eps;
        expectSameField(readWaveletFile(v3, ro), p.eps > f.eps ? prefixOracle(f, p.eps, quantisationStep(f, o)) : codedField(f, o));
    }
    EXPECT_LT(fs::file_size(v3), 64 * 1024u);
    // The bound's amplification at this size: the per-axis bound, no fine-grid loop.
    const Amplification amp = amplification(f.grid);
    EXPECT_FALSE(amp.exact);
    EXPECT_GT(amp.details, 1.0);
    fs::remove_all(dir);
}

// Lambda and L0 against a brute-force sum over every basis function, each the
// dense inverse transform of a unit coefficient (the dense transform is the
// oracle); and the per-axis bound is at least the exact maximum.
TEST(Progressive, AmplificationIsTheSumOfTheBasisFunctions) {
    for (int order : {2, 4, 6})
        for (auto n : {std::array<int, 3>{17, 9, 5}, std::array<int, 3>{13, 11, 7}, std::array<int, 3>{24, 10, 1}})
            for (bool periodic : {false, true}) {
                const GridHierarchy g(n, {periodic, periodic, periodic && n[2] > 1}, order);
                SCOPED_TRACE(g.describe());
                const std::int64_t P = g.paddedCount();
                std::vector<double> lambda(std::size_t(P), 0.0), l0(std::size_t(P), 0.0);
                for (std::int64_t k = 0; k < P; ++k) {
                    std::vector<double> c(std::size_t(P), 0.0);
                    c[std::size_t(k)] = 1.0;
                    inverseTransform(g, c);
                    int x, y, z;
                    g.unlinear(k, x, y, z);
                    std::vector<double>& out = g.pointLevel(x, y, z) == 0 ? l0 : lambda;
                    for (std::int64_t t = 0; t < P; ++t) out[std::size_t(t)] += std::abs(c[std::size_t(t)]);
                }
                const Amplification amp = amplification(g);
                ASSERT_TRUE(amp.exact);
                EXPECT_NEAR(amp.details, *std::max_element(lambda.begin(), lambda.end()), 1e-9);
                EXPECT_NEAR(amp.coarse, *std::max_element(l0.begin(), l0.end()), 1e-9);
                EXPECT_NEAR(lambda[std::size_t(g.linear(amp.at[0], amp.at[1], amp.at[2]))], amp.details, 1e-9);
                const Amplification bound = amplification(g, 0);
                EXPECT_FALSE(bound.exact);
                EXPECT_GE(bound.details, amp.details - 1e-12);
                EXPECT_GE(bound.coarse, amp.coarse - 1e-12);
            }
}

namespace {
/// psi_k(x0) for the wavelet of fine point k (tensor product of 1-D functions).
double waveletAt(const GridHierarchy& g, const std::array<AxisBasis, 3>& b, std::int64_t k, const std::array<int, 3>& x0) {
    int p[3];
    g.unlinear(k, p[0], p[1], p[2]);
    const int j = g.pointLevel(p[0], p[1], p[2]);
    double v = 1;
    for (int a = 0; a < 3; ++a) {
        const int la = g.axisLevel(a, j);
        v *= b[std::size_t(a)].sample(la, p[a] / b[std::size_t(a)].stride(la), x0[std::size_t(a)]);
    }
    return v;
}

struct Worst {
    double measured = 0, bound = 0, lambda = 0;
};

/// The worst field we can build for grid @p g at eps: coarse values 1, every
/// detail of magnitude just below the threshold (dropped) or, on the points
/// @p keptShare picks at random, just below 1.5 times it (kept, rounding to
/// the step q = eps||u|| with an error of almost q/2), each with the sign of
/// its wavelet at the point x0 where Lambda is largest. Written to a version-3
/// file at theta = 0.5, read back, decoded; C measured against the field.
Worst worstField(const GridHierarchy& g, double eps, double keptShare, const std::string& path, std::uint32_t seed) {
    const Amplification amp = amplification(g);
    std::array<AxisBasis, 3> b;
    for (int a = 0; a < 3; ++a) b[std::size_t(a)] = AxisBasis(g, a);
    const std::int64_t P = g.paddedCount();
    // ||u|| before the details are known: the coarse 1 plus at most eps*1.5*Lambda.
    // Scale the details by eps*M with M = 1 and measure ||u|| afterwards;
    // the threshold uses the measured norm, so scale down by (1 + 1.5 eps Lambda).
    const double M = 1.0, unit = eps * M / (1 + 1.5 * eps * amp.details);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u01(0, 1);
    std::vector<double> c(std::size_t(P), 0.0);
    std::vector<std::uint8_t> keep(std::size_t(P), 0);
    for (std::int64_t k = 0; k < P; ++k) {
        int x, y, z;
        g.unlinear(k, x, y, z);
        if (g.pointLevel(x, y, z) == 0) {
            c[std::size_t(k)] = M;
            continue;
        }
        const double w = waveletAt(g, b, k, amp.at);
        const double s = w >= 0 ? 1.0 : -1.0;
        const bool kept = u01(rng) < keptShare;
        c[std::size_t(k)] = s * unit * (kept ? 1.5 * (1 - 1e-9) : (1 - 1e-9));
        keep[std::size_t(k)] = kept;
    }
    std::vector<double> u = c;
    inverseTransform(g, u);
    double norm = 0;
    for (double x : u) norm = std::max(norm, std::abs(x));
    // Threshold: keep |d| > eps*norm (the kept ones are, the others are not), closed.
    for (std::int64_t k = 0; k < P; ++k) {
        if (keep[std::size_t(k)]) {
            EXPECT_GT(std::abs(c[std::size_t(k)]), eps * norm);
        } else if (c[std::size_t(k)] != M) {
            EXPECT_LE(std::abs(c[std::size_t(k)]), eps * norm);
        }
    }
    closeKeepMask(g, keep);
    WaveletField f = fieldFromDense(g, c, keep);
    f.eps = eps;
    f.normValue = norm;
    writeWaveletFile(path, f, progressive(0.5));
    const std::vector<double> back = decode(readWaveletFile(path));
    const std::vector<double> exact = cropVolume(g, u.data());
    Worst w;
    w.measured = maxAbsDiff(back, exact) / (eps * norm);
    w.lambda = amp.details;
    w.bound = maxErrorBound(amp, eps, norm, quantisationStep(f, progressive(0.5))) / (eps * norm);
    return w;
}
}  // namespace

// The bound max |u - u_file| <= Lambda*eps*||u|| + L0*qc/2 (theta <= 1) holds
// on the worst fields, and they reach it: C = Lambda up to the rounding of the
// construction. So C <= 5 holds exactly where Lambda <= 5 (small J), and the
// worst case of larger grids exceeds it; the test prints Lambda per case.
TEST(Progressive, WorstFieldsReachTheBoundAndNoFurther) {
    const fs::path dir = tempDir();
    const std::string path = (dir / "worst.wlt.h5").string();
    for (int order : {2, 4, 6})
        for (auto n : {std::array<int, 3>{17, 17, 17}, std::array<int, 3>{33, 17, 9}, std::array<int, 3>{37, 29, 31},
                       std::array<int, 3>{65, 33, 1}, std::array<int, 3>{129, 1, 1}})
            for (bool periodic : {false, true})
                for (double kept : {0.0, 0.3}) {
                    if (periodic && n[0] == 37) continue;
                    const std::array<int, 3> m = periodic ? std::array<int, 3>{n[0] - 1, std::max(1, n[1] - 1), std::max(1, n[2] - 1)} : n;
                    const GridHierarchy g(m, {periodic, periodic && m[1] > 1, periodic && m[2] > 1}, order);
                    SCOPED_TRACE(g.describe() + " kept " + std::to_string(kept));
                    const Worst w = worstField(g, 1e-3, kept, path, 11);
                    EXPECT_LE(w.measured, w.bound * (1 + 1e-9));
                    // Tight (padding can put x0 outside the input's extent: not checked there).
                    // With nothing kept, u(x0) = 1 + unit*Lambda is ||u|| and the
                    // error there unit*Lambda: C = unit*Lambda / (eps*(1 + unit*Lambda)).
                    if (!g.padded() && kept == 0) {
                        const double unit = 1e-3 / (1 + 1.5e-3 * w.lambda);
                        EXPECT_GE(w.measured, 0.9999 * unit * w.lambda / (1e-3 * (1 + unit * w.lambda)));
                    }
                    std::cout << "[ worst ] " << g.describe() << " kept " << kept << ": Lambda " << w.lambda << ", C " << w.measured
                              << ", bound " << w.bound << "\n";
                }
    fs::remove_all(dir);
}

// Corrupt version-3 payloads and tables: each an InputError naming the file and
// the problem, whole reads and prefix reads alike.
TEST(Progressive, RejectsCorruptSegments) {
    const fs::path dir = tempDir();
    const std::string good = (dir / "good.wlt.h5").string();
    const WaveletField f = encodeFeature({33, 17, 9}, 4, false, 1e-3);
    writeWaveletFile(good, f, progressive(0.5));
    ASSERT_GE(waveletFileSizes(good).prefixes.size(), 3u);
    struct Case {
        const char* name;
        const char* edit;
        const char* needle;
        double eps;
    };
    // 'segment_table' rows: class, details, index bytes, value bytes, index
    // code bytes, value code bytes, checksum (t = the table as S x 7).
    const Case cases[] = {
        {"trunc", "d=g['code'][...];del g['code'];g['code']=d[:len(d)-3]", "segments' code bytes add up", 0},
        {"trunc_both", "d=g['code'][...];del g['code'];g['code']=d[:len(d)-3];t=T();t[-1,5]-=3;W(t)", "value stream", 0},
        {"flip_first", "d=g['code'][...];d[12]^=0x55;g['code'][...]=d", "", 1e30},
        {"flip_mid", "t=T();o=int(t[:2,4:6].sum())+int(t[2,4])+2;d=g['code'][...];d[o]^=0x55;g['code'][...]=d", "", 1e-2},
        {"flip_last", "d=g['code'][...];d[len(d)-6]^=0x55;g['code'][...]=d", "", 0},
        {"eps_up", "a=g.attrs['segment_eps'];a[-2]=a[0]*4;g.attrs['segment_eps']=a", "segment table", 0},
        {"class_order", "t=T();t[1,0],t[2,0]=t[2,0],t[1,0];W(t)", "classes must fall", 0},
        {"details", "t=T();t[1,1]+=1;W(t)", "", 0},
        {"details_huge", "t=T();t[1,1]=10**15;W(t)", "detail_count", 0},
        {"details_max", "t=T();t[1,1]=2**63-1;t[2,1]=2**63-1;W(t)", "detail_count", 0},  // a fuzz finding: sums overflowed in waveletFileSizes
        {"code_huge", "t=T();t[1,4]=2**62;t[2,4]=2**62;W(t)", "negative or huge code bytes", 0},
        {"raw_huge", "t=T();t[1,3]=10**12;W(t)", "value_bytes", 0},
        {"split", "t=T();t[1,4]+=2;t[1,5]-=2;W(t)", "", 0},
        {"checksum", "t=T();t[1,6]^=1;W(t)", "checksum", 1e-2},
        {"count", "g.attrs['segment_count']=1", "segment_count", 0},
        {"short_table", "g.attrs['segment_eps']=g.attrs['segment_eps'][:2]", "segment_eps", 0},
        {"step", "g.attrs['class_step_log2']=0", "class_step_log2", 0},
    };
    std::string py = "import h5py,numpy as np,shutil\n"
                     "def T(): return np.array(g.attrs['segment_table']).reshape(-1,7)\n"
                     "def W(t): g.attrs['segment_table']=t.reshape(-1)\n";
    for (const Case& c : cases) {
        const std::string path = (dir / (std::string(c.name) + ".wlt.h5")).string();
        py += "shutil.copyfile('" + good + "','" + path + "')\ng=h5py.File('" + path + "','r+')\n" + c.edit + "\ng.close()\n";
    }
    const std::string script = (dir / "edit.py").string();
    std::ofstream(script) << py;
    ASSERT_EQ(std::system(("/usr/bin/python3 " + script).c_str()), 0) << "needs /usr/bin/python3 with h5py";
    // waveletFileSizes (info, the preflight) reads the table without the
    // grid: it must refuse what it sums (counts, code bytes) the same way.
    for (const char* name : {"trunc", "details_huge", "details_max", "code_huge", "count", "short_table"}) {
        SCOPED_TRACE(std::string("waveletFileSizes ") + name);
        const std::string path = (dir / (std::string(name) + ".wlt.h5")).string();
        EXPECT_THROW(waveletFileSizes(path), InputError);
    }
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string path = (dir / (std::string(c.name) + ".wlt.h5")).string();
        try {
            WaveletReadOptions ro;
            ro.eps = c.eps;
            readWaveletFile(path, ro);
            ADD_FAILURE() << "no error for " << path;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(c.needle), std::string::npos) << msg;
        }
    }
    fs::remove_all(dir);
}

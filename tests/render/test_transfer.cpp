#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>

#include <fstream>
#include <random>

#include "wavamr/error.h"
#include "wavamr/render/transfer_function.h"

using namespace wavamr;

TEST(TransferFunction, PiecewiseLinearAndClampedOutsideThePoints) {
    const TransferFunction tf = parseTransferFunction(
        R"({"range": [-1, 3], "colors": [[0, 0, 0, 1], [2, 1, 0.5, 0]], "opacity": [[-1, 0], [1, 4], [3, 2]]})");
    EXPECT_DOUBLE_EQ(tf.lo, -1);
    EXPECT_DOUBLE_EQ(tf.hi, 3);
    EXPECT_DOUBLE_EQ(tf.color(0.5).r, 0.25);
    EXPECT_DOUBLE_EQ(tf.color(0.5).g, 0.125);
    EXPECT_DOUBLE_EQ(tf.color(0.5).b, 0.75);
    EXPECT_DOUBLE_EQ(tf.color(-5).b, 1);   // clamped below
    EXPECT_DOUBLE_EQ(tf.color(9).r, 1);    // clamped above
    EXPECT_DOUBLE_EQ(tf.extinction(0), 2);
    EXPECT_DOUBLE_EQ(tf.extinction(2), 3);
    EXPECT_DOUBLE_EQ(tf.extinction(-3), 0);
    EXPECT_DOUBLE_EQ(tf.maxExtinction(), 4);
    // Round trip through the JSON text.
    const TransferFunction back = parseTransferFunction(transferFunctionJson(tf));
    EXPECT_EQ(back.colors, tf.colors);
    EXPECT_EQ(back.opacity, tf.opacity);
}

// The ray caster's lookup gives the same values as the reference evaluation.
TEST(TransferFunction, LookupEqualsTheReferenceEvaluation) {
    for (const char* name : {"viridis:quadratic", "hot:step", "rainbow:tent", "grayscale:constant", "coolwarm"}) {
        const TransferFunction tf = presetTransferFunction(name, -2.5, 7, 3.0);
        const TransferLookup lut(tf);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(-4, 9);
        for (int i = 0; i < 2000; ++i) {
            const double v = i < 20 ? tf.colors[std::size_t(i) % tf.colors.size()][0] : u(rng);
            Rgb c;
            double a;
            lut.evaluate(v, c, a);
            const Rgb r = tf.color(v);
            EXPECT_NEAR(c.r, r.r, 1e-15);
            EXPECT_NEAR(c.g, r.g, 1e-15);
            EXPECT_NEAR(c.b, r.b, 1e-15);
            EXPECT_NEAR(a, tf.extinction(v), 1e-15) << name << " v " << v;
        }
    }
}

TEST(TransferFunction, PresetsSpanTheRangeWithTheirRamp) {
    const TransferFunction tf = presetTransferFunction("grayscale:linear", 10, 20, 5);
    EXPECT_DOUBLE_EQ(tf.extinction(10), 0);
    EXPECT_DOUBLE_EQ(tf.extinction(15), 2.5);
    EXPECT_DOUBLE_EQ(tf.extinction(20), 5);
    EXPECT_DOUBLE_EQ(tf.color(17.5).g, 0.75);
    const TransferFunction t = presetTransferFunction("hot:tent", 0, 1, 1);
    EXPECT_DOUBLE_EQ(t.extinction(0.5), 1);
    EXPECT_DOUBLE_EQ(t.extinction(1), 0);
    EXPECT_THROW(presetTransferFunction("nosuchmap", 0, 1, 1), InputError);
    EXPECT_THROW(presetTransferFunction("viridis:nosuchramp", 0, 1, 1), InputError);
    EXPECT_THROW(presetTransferFunction("viridis", 1, 1, 1), InputError);
    for (const std::string& m : colorMapNames())
        for (const std::string& r : opacityRampNames()) EXPECT_NO_THROW(validate(presetTransferFunction(m + ":" + r, 0, 1, 1)));
}

TEST(TransferFunction, BadFilesAreInputErrorsThatNameTheFileAndTheProblem) {
    const std::pair<const char*, const char*> bad[] = {
        {"{\"colors\": [[0, 0, 0, 0]], \"opacity\": [[0, 1]]", "not valid JSON"},
        {"[1, 2]", "JSON object"},
        {R"({"opacity": [[0, 1]]})", "missing \"colors\""},
        {R"({"colors": [[0, 0, 0, 0]]})", "missing \"opacity\""},
        {R"({"colors": [[0, 0, 0]], "opacity": [[0, 1]]})", "array of 4 numbers"},
        {R"({"colors": [[0, 0, 1.5, 0]], "opacity": [[0, 1]]})", "[0, 1]"},
        {R"({"colors": [[0, 0, 0, 0]], "opacity": [[0, -1]]})", "extinction"},
        {R"({"colors": [[1, 0, 0, 0], [0, 1, 1, 1]], "opacity": [[0, 1]]})", "not sorted"},
        {R"({"range": [0, 1], "colors": [[0, 0, 0, 0], [2, 1, 1, 1]], "opacity": [[0, 1]]})", "outside the range"},
        {R"({"range": [1, 0], "colors": [[0, 0, 0, 0]], "opacity": [[0, 1]]})", "lo < hi"},
        {R"({"colors": [[0, 0, 0, "red"]], "opacity": [[0, 1]]})", "not a number"},
        {R"({"colours": [[0, 0, 0, 0]], "colors": [[0, 0, 0, 0]], "opacity": [[0, 1]]})", "unknown key"},
    };
    for (const auto& [text, what] : bad) {
        const std::string path = ::testing::TempDir() + "/bad_tf.json";
        std::ofstream(path) << text;
        try {
            readTransferFunction(path);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(what), std::string::npos) << msg;
        }
    }
    EXPECT_THROW(readTransferFunction("/nonexistent/tf.json"), InputError);
    // A FIFO must not block the reader (issue 15): it is refused after a stat.
    const std::string fifo = ::testing::TempDir() + "/tf_fifo.json";
    std::remove(fifo.c_str());
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    try {
        readTransferFunction(fifo);
        ADD_FAILURE() << "a FIFO was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
    std::remove(fifo.c_str());
}

TEST(TransferFunction, BackgroundColours) {
    const Rgb a = parseRgb("0.1,0.2,1");
    EXPECT_DOUBLE_EQ(a.g, 0.2);
    const Rgb b = parseRgb("255,0,51");
    EXPECT_DOUBLE_EQ(b.r, 1);
    EXPECT_DOUBLE_EQ(b.b, 0.2);
    EXPECT_THROW(parseRgb("1,2"), InputError);
    EXPECT_THROW(parseRgb("1,x,2"), InputError);
    EXPECT_THROW(parseRgb("-1,0,0"), InputError);
    EXPECT_THROW(parseRgb("300,0,0"), InputError);
}

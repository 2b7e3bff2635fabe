// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <locale>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <locale.h>
#include <sys/stat.h>

#include "base/units.h"
#include "store/calibration_store.h"
#include "store_test_support.h"

namespace accel {
namespace {

using test::sameRecord;
using test::sampleRecord;

std::string readAll(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// The sample file with the line starting with `key` replaced (or removed
// when `line` is empty).
std::string edited(const std::string& key, const std::string& line) {
    std::istringstream in(formatCalibration(sampleRecord()));
    std::string out, current;
    bool found = false;
    while (std::getline(in, current)) {
        if (current.starts_with(key + " =") || current == key) {
            found = true;
            if (!line.empty())
                out += line + "\n";
        } else {
            out += current + "\n";
        }
    }
    EXPECT_TRUE(found) << key;
    return out;
}

// Line number (1-based) of the line starting with `key` in the sample file.
int lineOf(const std::string& key) {
    std::istringstream in(formatCalibration(sampleRecord()));
    std::string current;
    for (int n = 1; std::getline(in, current); ++n)
        if (current.starts_with(key + " =") || current == key)
            return n;
    return -1;
}

// Issue 13: an S of 1e6 I loaded; the fit's plausibility checks apply on load.
TEST(CalibrationStore, ImplausibleCalibrationIsRefusedOnLoad) {
    CalibrationRecord record = sampleRecord();
    record.model.S = 1e6 * Mat3::Identity();
    const auto parsed = parseCalibration(formatCalibration(record));
    ASSERT_FALSE(parsed);
    EXPECT_EQ(parsed.error().code, -EINVAL);
    EXPECT_NE(parsed.error().message.find("implausible calibration: Scale factor Sxx"),
              std::string::npos)
        << parsed.error().message;
}

TEST(CalibrationStore, FormatIsVersionedAndReadable) {
    std::string text = formatCalibration(sampleRecord());
    EXPECT_NE(text.find("[calibration]\nformat = accelcal-calibration/1\n"), std::string::npos)
        << text;
    EXPECT_NE(text.find("\nscale = 0.000598\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\ngravity = 9.80665\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\ndevice = mpu6050\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\ncreated = 2026-12-12T10:37:01.123456Z\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\nS.row1 = 0.00031415926535897 0.9987654321098766 "
                        "0.00012345678901234\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("\n[metrics]\nconditioning = 3.7\nposes = 9\n"), std::string::npos) << text;
}

TEST(CalibrationStore, RoundTripIsBitExact) {
    CalibrationRecord original = sampleRecord();
    EXPECT_TRUE(test::readsBackAs(formatCalibration(original), original));
}

TEST(CalibrationStore, RoundTripIsBitExactForRandomRecords) {
    std::mt19937_64 random(20261212);
    std::uniform_real_distribution<double> small(-1e-2, 1e-2), offset(-2, 2);
    std::uniform_int_distribution<uint64_t> bits;
    for (int i = 0; i < 2000; ++i) {
        CalibrationRecord r = sampleRecord();
        for (int a = 0; a < 3; ++a) {
            r.model.S(a, a) = 1 + small(random) * 10;
            r.model.O[a] = offset(random);
            for (int b = a + 1; b < 3; ++b)
                r.model.S(a, b) = r.model.S(b, a) = small(random);
        }
        // Any finite double must survive as a metric, however odd.
        double odd;
        do {
            uint64_t pattern = bits(random);
            std::memcpy(&odd, &pattern, sizeof odd);
        } while (!std::isfinite(odd));
        r.metrics["odd"] = odd;
        r.metrics["tiny"] = std::numeric_limits<double>::denorm_min();
        r.metrics["huge"] = std::numeric_limits<double>::max();
        r.createdAtUs = int64_t(bits(random) % 4'000'000'000'000'000ULL);
        auto parsed = parseCalibration(formatCalibration(r));
        ASSERT_TRUE(parsed) << parsed.error().message << "\n" << formatCalibration(r);
        ASSERT_TRUE(sameRecord(*parsed, r)) << formatCalibration(r);
    }
}

// Under a comma-decimal locale printf/strtod would write "0,000598" and read
// "0.000598" as 0: the store must not care.  The locale comes from the
// Debian package locales-all (scripts/deps/packaging.txt); without it this
// test fails rather than passing without having tested anything.
TEST(CalibrationStore, RoundTripIsExactUnderCommaDecimalLocale) {
    locale_t german = ::newlocale(LC_ALL_MASK, "de_DE.UTF-8", nullptr);
    ASSERT_NE(german, nullptr) << "locale de_DE.UTF-8 is missing: install locales-all";
    ::freelocale(german);

    std::string cText = formatCalibration(sampleRecord());
    ASSERT_NE(std::setlocale(LC_ALL, "de_DE.UTF-8"), nullptr);
    std::locale::global(std::locale("de_DE.UTF-8"));
    char probe[16];
    std::snprintf(probe, sizeof probe, "%.1f", 0.5);
    EXPECT_STREQ(probe, "0,5") << "the locale is not comma-decimal, the test proves nothing";

    std::string germanText = formatCalibration(sampleRecord());
    auto fromC = parseCalibration(cText);
    auto fromGerman = parseCalibration(germanText);

    std::locale::global(std::locale::classic());
    std::setlocale(LC_ALL, "C");

    EXPECT_EQ(germanText, cText);
    ASSERT_TRUE(fromC) << fromC.error().message;
    ASSERT_TRUE(fromGerman) << fromGerman.error().message;
    EXPECT_TRUE(sameRecord(*fromC, sampleRecord()));
    EXPECT_TRUE(sameRecord(*fromGerman, sampleRecord()));
}

struct Malformed {
    std::string name;
    std::string text;
    std::string message; // a part of the expected error message
};

std::vector<Malformed> malformedFiles() {
    auto line = [](const std::string& key) { return "line " + std::to_string(lineOf(key)); };
    return {
        {"empty", "", "not an accelcal calibration file"},
        {"only a comment", "# nothing\n", "not an accelcal calibration file"},
        {"not ini", "hello world\n", "line 1: expected 'key = value'"},
        {"broken section", "[calibration\nformat = accelcal-calibration/1\n", "line 1: expected"},
        {"newer version", edited("format", "format = accelcal-calibration/4"),
         line("format") + ": format 'accelcal-calibration/4' is not supported"},
        {"other format", edited("format", "format = something-else/1"),
         line("format") + ": 'something-else/1' is not an accelcal calibration format"},
        {"no format", edited("format", ""), "'format = accelcal-calibration/1' must come first"},
        {"short row", edited("S.row1", "S.row1 = 1 0"),
         line("S.row1") + ": S.row1: expected 3 numbers, got 2"},
        {"long row", edited("S.row2", "S.row2 = 0 0 1 0"),
         line("S.row2") + ": S.row2: expected 3 numbers, got more"},
        {"comma decimal", edited("scale", "scale = 0,000598"),
         line("scale") + ": scale: '0,000598' is not a number"},
        {"word", edited("gravity", "gravity = nine"),
         line("gravity") + ": gravity: 'nine' is not a number"},
        {"nan in S", edited("S.row0", "S.row0 = nan 0 0"),
         line("S.row0") + ": S.row0: 'nan' is not a finite number"},
        {"inf in O", edited("O", "O = 0 inf 0"), line("O") + ": O: 'inf' is not a finite number"},
        {"nan scale", edited("scale", "scale = NaN"), "scale: 'NaN' is not a"},
        {"nan metric", edited("residual_rms", "residual_rms = nan"),
         line("residual_rms") + ": residual_rms: 'nan' is not a finite number"},
        {"bad metric name", edited("residual_rms", "residual rms = 1"),
         line("residual_rms") + ": metric name 'residual rms'"},
        {"unknown key", edited("method", "colour = blue"),
         line("method") + ": unknown key 'colour' in [calibration]"},
        {"unknown section", formatCalibration(sampleRecord()) + "[extra]\nx = 1\n",
         "unknown section [extra]"},
        {"outside a section", "x = 1\n" + formatCalibration(sampleRecord()),
         "line 1: 'x' outside a section"},
        {"repeated key", edited("O", "O = 0 0 0\nO = 1 1 1"),
         std::to_string(lineOf("O") + 1) + ": [calibration] O given twice"},
        {"missing O", edited("O", ""), "[calibration] O is missing"},
        {"missing row", edited("S.row2", ""), "[calibration] S.row2 is missing"},
        {"bad date", edited("created", "created = 2026-02-30T10:00:00Z"),
         line("created") + ": created: '2026-02-30T10:00:00Z' is not an ISO 8601"},
        {"local time", edited("created", "created = 2026-12-12T10:00:00"), "is not an ISO 8601"},
        {"zero scale", edited("scale", "scale = 0"), "scale 0 is not a positive number"},
        {"negative gravity", edited("gravity", "gravity = -9.8"),
         "gravity -9.8 is not a positive number"},
        {"asymmetric", edited("S.row0", "S.row0 = 1 0.1 0"), "S is not symmetric"},
        {"not positive definite",
         edited("S.row2", "S.row2 = -0.00027182818284590 "
                          "0.00012345678901234 -1"),
         "S is not positive definite"},
        // Issue 13: the store gets the fit's plausibility checks.
        {"offset of 3 g", edited("O", "O = 0 29.4 0"), "implausible calibration: Offset Oy"},
        {"gravity in g", edited("gravity", "gravity = 1"),
         "gravity: 1 m/s^2 is not a local gravity"},
        {"temperature word", edited("gravity", "gravity = 9.80665\ntemperature = warm"),
         std::to_string(lineOf("gravity") + 1) + ": temperature: 'warm' is not a number"},
        {"temperature nan", edited("gravity", "gravity = 9.80665\ntemperature = nan"),
         "temperature: 'nan' is not a finite number"},
        {"temperature out of range", edited("gravity", "gravity = 9.80665\ntemperature = 300"),
         "temperature 300 degC is outside -40..125 degC"},
        {"nul byte", std::string("[calibration]\nformat = x\0y\n", 27), "line 2: NUL byte"},
        {"overlong line", edited("method", "method = " + std::string(300, 'm')),
         line("method") + ": longer than"},
    };
}

TEST(CalibrationStore, MalformedFilesAreRefusedWithReason) {
    for (const Malformed& m : malformedFiles()) {
        auto parsed = parseCalibration(m.text);
        ASSERT_FALSE(parsed) << m.name << " was accepted:\n" << m.text;
        EXPECT_NE(parsed.error().message.find(m.message), std::string::npos)
            << m.name << ": '" << parsed.error().message << "' lacks '" << m.message << "'";
        EXPECT_LT(parsed.error().code, 0) << m.name;
    }
}

// Issue 16: the die temperature the calibration was made at, optional so
// that files written before it (and devices without the channel) load.
TEST(CalibrationStore, TemperatureIsOptionalAndRoundTripsExactly) {
    CalibrationRecord record = sampleRecord();
    EXPECT_EQ(formatCalibration(record).find("temperature"), std::string::npos);
    auto older = parseCalibration(formatCalibration(record));
    ASSERT_TRUE(older) << older.error().message;
    EXPECT_FALSE(older->temperatureC);

    record.temperatureC = 31.412345678901232;
    const std::string text = formatCalibration(record);
    EXPECT_NE(text.find("\ngravity = 9.80665\ntemperature = 31.412345678901232\n"),
              std::string::npos)
        << text;
    EXPECT_TRUE(test::readsBackAs(text, record));
    for (double t : {-40.0, 125.0})
        EXPECT_TRUE(validateCalibration((record.temperatureC = t, record)));
    for (double t : {-40.5, 125.5, std::numeric_limits<double>::quiet_NaN()})
        EXPECT_FALSE(validateCalibration((record.temperatureC = t, record))) << t;
}

// Issue 16: calib-wizard thermal's O(T) in its own [thermal] section; files
// without one (all older files) load as before.
TEST(CalibrationStore, ThermalDriftHasItsOwnSectionAndRoundTripsExactly) {
    CalibrationRecord record = sampleRecord();
    record.temperatureC = 31.4;
    EXPECT_EQ(formatCalibration(record).find("[thermal]"), std::string::npos);
    ThermalDrift drift;
    drift.referenceC = 31.4;
    drift.minC = 24.75;
    drift.maxC = 45.5;
    drift.coefficients = {{{0.0049033249999999998, 0}, {-0.0012, 0}, {0.00882, 2.5e-5}}};
    drift.degree = {1, 1, 2};
    record.thermal = drift;
    const std::string text = formatCalibration(record);
    EXPECT_NE(text.find("\n[thermal]\nreference = 31.4\nrange = 24.75 45.5\n"
                        "c1 = 0.004903325 -0.0012 0.00882\nc2 = 0 0 2.5e-05\n"),
              std::string::npos)
        << text;
    EXPECT_TRUE(test::readsBackAs(text, record));

    // Refused: a section missing a key, a range that does not increase,
    // coefficients no MPU6050 has, an unknown key.
    const std::string head = text.substr(0, text.find("[thermal]"));
    for (const auto& [section, why] : std::vector<std::pair<std::string, std::string>>{
             {"[thermal]\nreference = 30\nrange = 20 40\nc1 = 0 0 0\n", "c2 is missing"},
             {"[thermal]\nreference = 30\nrange = 40 20\nc1 = 0 0 0\nc2 = 0 0 0\n",
              "range increasing"},
             {"[thermal]\nreference = 30\nrange = 20\nc1 = 0 0 0\nc2 = 0 0 0\n",
              "expected 2 numbers"},
             {"[thermal]\nreference = 30\nrange = 20 40\nc1 = 0.5 0 0\nc2 = 0 0 0\n",
              "ten times the datasheet"},
             {"[thermal]\nreference = 30\nrange = 20 40\nc1 = 0 0 0\nc2 = 0 0 0\nc3 = 1 1 1\n",
              "unknown key 'c3'"},
         }) {
        auto bad = parseCalibration(head + section);
        ASSERT_FALSE(bad) << section;
        EXPECT_NE(bad.error().message.find(why), std::string::npos) << bad.error().message;
    }
}

// Issue 26: the fit's datasheet bound holds for what the daemon loads.  A
// stored model that corrects 90 mg at the calibration's temperature (as the
// unbounded fit of a short cold recording did) is not applied; the static
// calibration stands.  Storing one is refused.
TEST(CalibrationStore, AThermalModelBeyondTheDatasheetEnvelopeIsNotApplied) {
    CalibrationRecord record = sampleRecord();
    record.temperatureC = 25;
    const std::string head = formatCalibration(record);
    // 2.29 mg/degC on x from -18.2 to 25 degC: 99.1 mg at -18.2 degC.
    const std::string section =
        "\n[thermal]\nreference = 25\nrange = -18.2 25\nc1 = 0.0225 0 0\nc2 = 0 0 0\n";
    auto loaded = parseCalibration(head + section);
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_FALSE(loaded->thermal);
    EXPECT_NE(loaded->thermalRefused.find("x offset by 99.1 mg at -18.2 degC"), std::string::npos)
        << loaded->thermalRefused;
    EXPECT_NE(loaded->thermalRefused.find("+-35 mg"), std::string::npos);
    EXPECT_TRUE(loaded->model.S.isApprox(record.model.S));

    ThermalDrift drift;
    drift.referenceC = 25;
    drift.minC = -18.2;
    drift.maxC = 25;
    drift.coefficients[0] = {0.0225, 0};
    record.thermal = drift;
    const auto refused = validateCalibration(record);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().message.find("[thermal] the model is refused"), std::string::npos)
        << refused.error().message;
    // Within it (0.5 mg/degC, 21.6 mg at the far end): kept.
    record.thermal->coefficients[0] = {0.5 * kMilliG, 0};
    EXPECT_TRUE(validateCalibration(record));
    auto kept = parseCalibration(formatCalibration(record));
    ASSERT_TRUE(kept) << kept.error().message;
    EXPECT_TRUE(kept->thermal);
    EXPECT_TRUE(kept->thermalRefused.empty());
}

TEST(CalibrationStore, HandWrittenFileWithCommentsAndBlanksIsAccepted) {
    const char* text = "; written by hand\n"
                       "[calibration]\n"
                       "format = accelcal-calibration/1\n"
                       "  scale   =   0.000598  \n"
                       "gravity=9.7915\n"
                       "S.row0 = 1 0 0\n"
                       "S.row1 = 0\t1 0\n"
                       "S.row2 = 0 0 +1.0\n"
                       "O = 0.1 -0.2 0.3 ; inline comment\n";
    auto parsed = parseCalibration(text);
    ASSERT_TRUE(parsed) << parsed.error().message;
    EXPECT_EQ(parsed->model.S, Mat3::Identity());
    EXPECT_EQ(parsed->model.O, Vec3(0.1, -0.2, 0.3));
    EXPECT_EQ(parsed->gravity, 9.7915);
    EXPECT_TRUE(parsed->device.empty());
}

TEST(CalibrationStore, ValidationChecksMatrixNumbersAndScale) {
    EXPECT_TRUE(validateCalibration(sampleRecord(), 0.000598));
    // Print rounding of in_accel_scale is tolerated, a different range is not.
    EXPECT_TRUE(validateCalibration(sampleRecord(), 0.000598 * (1 + 1e-9)));
    auto wrongScale = validateCalibration(sampleRecord(), 0.001196);
    ASSERT_FALSE(wrongScale);
    EXPECT_NE(wrongScale.error().message.find("made at scale 0.000598 but the device now "
                                              "reports 0.001196"),
              std::string::npos)
        << wrongScale.error().message;

    CalibrationRecord r = sampleRecord();
    r.model.S(1, 1) = std::nan("");
    EXPECT_FALSE(validateCalibration(r));
    r = sampleRecord();
    r.model.O[2] = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(validateCalibration(r));
    r = sampleRecord();
    r.model.S = Vec3(1, 1, 0).asDiagonal(); // singular
    auto singular = validateCalibration(r);
    ASSERT_FALSE(singular);
    EXPECT_NE(singular.error().message.find("not positive definite"), std::string::npos);
    r = sampleRecord();
    r.model.S(0, 2) += 1e-6;
    EXPECT_FALSE(validateCalibration(r));
    r = sampleRecord();
    r.metrics["bad"] = std::nan("");
    EXPECT_FALSE(validateCalibration(r));
    r = sampleRecord();
    r.device = "mpu\n6050";
    EXPECT_FALSE(validateCalibration(r));
    r = sampleRecord();
    r.method = "fit; rm -rf";
    EXPECT_FALSE(validateCalibration(r));
    r = sampleRecord();
    r.metrics["with space"] = 1;
    EXPECT_FALSE(validateCalibration(r));
    r = sampleRecord();
    r.createdAtUs = std::numeric_limits<int64_t>::min();
    EXPECT_FALSE(validateCalibration(r));
}

TEST(CalibrationStore, SaveAndLoadRoundTrip) {
    test::TempDir dir;
    ASSERT_FALSE(dir.path().empty());
    std::string path = dir.file("calibration.conf");
    mode_t old = ::umask(077);
    auto saved = saveCalibration(path, sampleRecord());
    ::umask(old);
    ASSERT_TRUE(saved) << saved.error().message;

    auto loaded = loadCalibration(path);
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_TRUE(sameRecord(*loaded, sampleRecord()));
    EXPECT_EQ(readAll(path), formatCalibration(sampleRecord()));

    struct stat st {};
    ASSERT_EQ(::stat(path.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0644u) << "calib-wizard reads the file as any user";

    // Replacing it leaves exactly one file: no temporaries behind.
    ASSERT_TRUE(saveCalibration(path, sampleRecord(0.001)));
    EXPECT_TRUE(sameRecord(*loadCalibration(path), sampleRecord(0.001)));
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(CalibrationStore, InvalidRecordIsNeverWritten) {
    test::TempDir dir;
    std::string path = dir.file("calibration.conf");
    ASSERT_TRUE(saveCalibration(path, sampleRecord()));
    CalibrationRecord bad = sampleRecord();
    bad.model.S(0, 0) = -1;
    auto saved = saveCalibration(path, bad);
    ASSERT_FALSE(saved);
    EXPECT_NE(saved.error().message.find("Failed to save calibration to " + path),
              std::string::npos)
        << saved.error().message;
    EXPECT_EQ(readAll(path), formatCalibration(sampleRecord()));
}

TEST(CalibrationStore, LoadReportsMissingAndBadFiles) {
    test::TempDir dir;
    auto missing = loadCalibration(dir.file("nothing.conf"));
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, -ENOENT);
    EXPECT_NE(missing.error().message.find("nothing.conf"), std::string::npos);

    auto directory = loadCalibration(dir.path());
    ASSERT_FALSE(directory);
    EXPECT_NE(directory.error().message.find("not a regular file"), std::string::npos);

    std::string path = dir.file("calibration.conf");
    std::ofstream(path) << edited("O", "O = 1 2");
    auto bad = loadCalibration(path);
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find(path + ": line " + std::to_string(lineOf("O")) +
                                       ": O: expected 3 numbers"),
              std::string::npos)
        << bad.error().message;

    std::ofstream(path) << std::string(100 * 1024, '#');
    auto huge = loadCalibration(path);
    ASSERT_FALSE(huge);
    EXPECT_EQ(huge.error().code, -EFBIG);
}

TEST(CalibrationStore, SaveRemovesTemporariesLeftByAnInterruptedWrite) {
    test::TempDir dir;
    const std::string path = dir.file("calibration.conf");
    // What a SIGKILL between linking the temporary file and the rename
    // leaves; a file of the user's own with a similar name stays.
    std::ofstream(dir.file(".calibration.conf.0123456789abcdef")) << "torn";
    std::ofstream(dir.file(".calibration.conf.keep-me")) << "mine";
    ASSERT_TRUE(saveCalibration(path, sampleRecord()));
    EXPECT_FALSE(std::filesystem::exists(dir.file(".calibration.conf.0123456789abcdef")));
    EXPECT_TRUE(std::filesystem::exists(dir.file(".calibration.conf.keep-me")));
    EXPECT_TRUE(sameRecord(*loadCalibration(path), sampleRecord()));
}

TEST(CalibrationStore, SaveIntoMissingDirectoryFails) {
    test::TempDir dir;
    auto saved = saveCalibration(dir.file("no/such/dir/calibration.conf"), sampleRecord());
    ASSERT_FALSE(saved);
    EXPECT_EQ(saved.error().code, -ENOENT);
    EXPECT_NE(saved.error().message.find("Failed to open directory"), std::string::npos);
}

TEST(CalibrationStore, TimestampsAreIso8601WithMicroseconds) {
    EXPECT_EQ(formatTimestampUs(0), "1970-01-01T00:00:00.000000Z");
    EXPECT_EQ(formatTimestampUs(-1), "1969-12-31T23:59:59.999999Z");
    EXPECT_EQ(formatTimestampUs(1797071821123456), "2026-12-12T10:37:01.123456Z");
    EXPECT_EQ(parseTimestampUs("2026-12-12T10:37:01.123456Z"), 1797071821123456);
    EXPECT_EQ(parseTimestampUs("2026-12-12T10:37:01Z"), 1797071821000000);
    EXPECT_EQ(parseTimestampUs("2026-12-12T10:37:01.5Z"), 1797071821500000);
    EXPECT_EQ(parseTimestampUs("1969-12-31T23:59:59.999999Z"), -1);
    for (const char* bad :
         {"", "2026-12-12", "2026-12-12T10:37:01", "2026-13-01T00:00:00Z", "2026-02-29T00:00:00Z",
          "2026-12-12T24:00:00Z", "2026-12-12T10:37:01.1234567Z", "2026-12-12T10:37:01.Z",
          "2026-12-12 10:37:01Z", "2026-12-12T10:37:0xZ"})
        EXPECT_FALSE(parseTimestampUs(bad)) << bad;
    int64_t now = currentTimeUs();
    EXPECT_EQ(parseTimestampUs(formatTimestampUs(now)), now);
}

TEST(CalibrationStore, IdsAreRandomHex) {
    std::string a = newCalibrationId(), b = newCalibrationId();
    EXPECT_EQ(a.size(), 32u);
    EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos) << a;
    EXPECT_NE(a, b);
}

} // namespace
} // namespace accel

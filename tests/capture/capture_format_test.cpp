// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>
#include <cstdio>
#include <fstream>

#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/text_escape.h"
#include "capture/capture.h"
#include "capture/recording.h"
#include "capture/text_rows.h"

namespace accel {
namespace {

Capture sampleCapture() {
    Capture capture;
    capture.scale = 0.000598;
    capture.gravity = 9.7915;
    capture.rateHz = 50;
    capture.device = "mpu6050";
    capture.poses.push_back({"+Z up", {{-12, -812, 15032}, {-208, -828, 14796}}});
    capture.poses.push_back({"+X+Y tilt", {{11500, 11600, -30}, {11499, 11610, -32768}}});
    return capture;
}

TEST(CaptureFormat, CaptureJsonRoundTripsExactly) {
    const Capture capture = sampleCapture();
    const std::string text = formatCaptureJson(capture);
    const auto back = parseCaptureJson(text);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->scale, capture.scale);
    EXPECT_EQ(back->gravity, capture.gravity);
    EXPECT_EQ(back->rateHz, capture.rateHz);
    EXPECT_EQ(back->device, capture.device);
    ASSERT_EQ(back->poses.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(back->poses[i].label, capture.poses[i].label);
        EXPECT_EQ(back->poses[i].counts, capture.poses[i].counts);
    }
    EXPECT_EQ(formatCaptureJson(*back), text);
}

// Issue 16: the pose's mean die temperature, optional; files without it
// (all of them before) read as before.
TEST(CaptureFormat, CaptureJsonCarriesTheOptionalPoseTemperature) {
    Capture capture = sampleCapture();
    EXPECT_EQ(formatCaptureJson(capture).find("temperature_c"), std::string::npos);
    capture.poses[0].temperatureC = 31.412345678901232;
    const std::string text = formatCaptureJson(capture);
    EXPECT_NE(text.find("{\"label\":\"+Z up\",\"samples\":[[-12"), std::string::npos) << text;
    EXPECT_NE(text.find("\"temperature_c\":31.412345678901232"), std::string::npos) << text;
    const auto back = parseCaptureJson(text);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->poses[0].temperatureC, 31.412345678901232);
    EXPECT_FALSE(back->poses[1].temperatureC);
    EXPECT_EQ(formatCaptureJson(*back), text);
}

TEST(CaptureFormat, CaptureJsonHasTheDesignedShape) {
    const std::string text = formatCaptureJson(sampleCapture());
    EXPECT_NE(text.find("\"format\":\"accelcal-capture/1\""), std::string::npos);
    EXPECT_NE(text.find("\"samples\":[[-12,-812,15032]"), std::string::npos);
    EXPECT_NE(text.find("\"g\":9.7915"), std::string::npos);
    EXPECT_NE(text.find("\"rate_hz\":50"), std::string::npos);
}

TEST(CaptureFormat, CaptureJsonOptionalFieldsMayBeAbsent) {
    const auto capture = parseCaptureJson(
        R"({"format":"accelcal-capture/1","scale":0.000598,"poses":[{"samples":[[1,2,3]]}]})");
    ASSERT_TRUE(capture) << capture.error().message;
    EXPECT_FALSE(capture->gravity);
    EXPECT_EQ(capture->rateHz, 0);
    EXPECT_EQ(capture->poses[0].label, "");
}

TEST(CaptureFormat, CaptureJsonKeepsGarbageSamplesForScreening) {
    // Strings, null and out-of-int16 values are kept (as NaN or as they are)
    // so that the screening counts and drops them, naming the pose.
    const auto capture = parseCaptureJson(
        R"({"format":"accelcal-capture/1","scale":0.000598,
            "poses":[{"label":"a","samples":[[1,"x",3],[null,2,3],[40000,0,1.5]]}]})");
    ASSERT_TRUE(capture) << capture.error().message;
    const auto& counts = capture->poses[0].counts;
    EXPECT_TRUE(std::isnan(counts[0][1]));
    EXPECT_TRUE(std::isnan(counts[1][0]));
    EXPECT_EQ(counts[2][0], 40000);
    EXPECT_EQ(counts[2][2], 1.5);
    // NaN is written as null and reads back as NaN.
    const auto back = parseCaptureJson(formatCaptureJson(*capture));
    ASSERT_TRUE(back);
    EXPECT_TRUE(std::isnan(back->poses[0].counts[0][1]));
}

// A pose with an empty "samples" array, or with only malformed rows, is
// kept for screening to reject, and what the reader accepts is written back
// in a form it accepts again (the fuzzer found the pair disagreeing).
TEST(CaptureFormat, CaptureJsonKeepsAnEmptyPoseAndWritesItBack) {
    const auto capture = parseCaptureJson(
        R"({"format":"accelcal-capture/1","scale":1,
            "poses":[{"label":"a","samples":[[1,2,3]]},{"label":"b","samples":[]},
                     {"label":"c","samples":[[1,2],[4,5,6,7]]}]})");
    ASSERT_TRUE(capture) << capture.error().message;
    ASSERT_EQ(capture->poses.size(), 3u);
    EXPECT_TRUE(capture->poses[1].counts.empty());
    EXPECT_EQ(capture->poses[2].malformed, 2u);
    const auto back = parseCaptureJson(formatCaptureJson(*capture));
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->poses.size(), 3u);
}

struct Malformed {
    const char* text;
    const char* message; // part of the error
};

class MalformedCapture : public testing::TestWithParam<Malformed> {};

TEST_P(MalformedCapture, IsRefusedWithAReason) {
    const auto capture = parseCaptureJson(GetParam().text);
    ASSERT_FALSE(capture);
    EXPECT_EQ(capture.error().code, -EINVAL);
    EXPECT_NE(capture.error().message.find(GetParam().message), std::string::npos)
        << capture.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Unit, MalformedCapture,
    testing::Values(
        Malformed{"{\"format\":\n\"accelcal-capture/1\",\n\"scale\": 1,,}",
                  "not valid JSON at line 3, column 12"},
        Malformed{"{\"format\": \"accelcal-capture/1\", \"poses\": [", "ends early"},
        Malformed{"", "Failed to parse capture"}, Malformed{"[1, 2]", "not a JSON object"},
        Malformed{R"({"format":"accelcal-capture/2","scale":1,"poses":[]})", "accelcal-capture/2"},
        Malformed{R"({"scale":1,"poses":[]})", "missing \"format\""},
        Malformed{R"({"format":"accelcal-capture/1","poses":[]})", "missing \"scale\""},
        Malformed{R"({"format":"accelcal-capture/1","scale":-1,"poses":[]})", "positive"},
        Malformed{R"({"format":"accelcal-capture/1","scale":"1","poses":[]})", "positive"},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":[]})", "no poses"},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":{}})", "must be an array"},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":[{"label":"a"}]})",
                  "pose 1: \"samples\""},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":[{"samples":[[1,2,3]]},
                      {"label":7,"samples":[[1,2,3]]}]})",
                  "pose 2: \"label\""},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"g":NaN,"poses":[]})", "line 1"},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":[{"temperature_c":"warm",
                      "samples":[[1,2,3]]}]})",
                  "pose 1: \"temperature_c\" must be a number of degC within -40..125"},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":[{"samples":[[1,2,3]],
                      "temperature_c":300}]})",
                  "pose 1: \"temperature_c\""},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":[{"temperature_c":[25],
                      "samples":[[1,2,3]]}]})",
                  "pose 1: \"temperature_c\""},
        Malformed{R"({"format":"accelcal-capture/1","scale":1,"poses":[{"temperature_c":null,
                      "samples":[[1,2,3]]}]})",
                  "pose 1: \"temperature_c\""}));

TEST(CaptureFormat, RecordingCsvWithRateHeader) {
    const auto recording = parseRecording("Fs,100\nLogging Type,0\nInitialization time,36.5\n"
                                          "Waiting time,3\nax,ay,az,gx,gy,gz\n"
                                          "-12,-812,15032,-447,156,-86\r\n"
                                          "-208,-828,14796,-398,132,-63\n");
    ASSERT_TRUE(recording) << recording.error().message;
    EXPECT_EQ(recording->rateHz, 100);
    EXPECT_EQ(recording->initStaticSeconds, 36.5);
    ASSERT_EQ(recording->counts.size(), 2u);
    EXPECT_EQ(recording->counts[1], (std::array<double, 3>{-208, -828, 14796}));
}

TEST(CaptureFormat, RecordingCsvRateFromTimeColumn) {
    const auto recording = parseRecording("t,ax,ay,az\n0,1,2,3\n0.02,1,2,3\n0.04,1,2,3\n");
    ASSERT_TRUE(recording) << recording.error().message;
    EXPECT_NEAR(recording->rateHz, 50, 1e-9);
}

TEST(CaptureFormat, RecordingImuTkWhitespaceText) {
    const auto recording = parseRecording("   2.9840000e-02   3.3108000e+04   3.3329000e+04   "
                                          "3.6429000e+04\n 3.9840000e-02 33096 33336 36437\n");
    ASSERT_TRUE(recording) << recording.error().message;
    EXPECT_NEAR(recording->rateHz, 100, 1e-6);
    EXPECT_EQ(recording->counts[0][0], 33108);
}

TEST(CaptureFormat, RecordingErrorsNameTheLine) {
    struct Case {
        const char* text;
        const char* message;
    };
    for (const Case& c : {
             Case{"Fs,100\nax,ay,az\n1,2\n", "no valid rows (1 dropped; the first: line 3: "
                                             "expected 3 fields, found 2)"},
             Case{"Fs,100\nax,ay,az\n1,zz,3\n", "line 3: field 2 (\"zz\") is not a number"},
             Case{"ax,ay,az\n1,2,3\n", "no sample rate"},
             Case{"Fs,fast\nax,ay,az\n1,2,3\n", "line 1: rate"},
             Case{"Fs,100\nsome,thing,else\n", "line 2"},
             Case{"0.0 1 2\n0.01 1 2\n", "line 1: expected 4 fields"},
             Case{"\n\n", "empty"},
             Case{"Fs,100\nax,ay,az\n", "no samples"},
         }) {
        const auto recording = parseRecording(c.text);
        ASSERT_FALSE(recording) << c.text;
        EXPECT_NE(recording.error().message.find(c.message), std::string::npos)
            << recording.error().message;
    }
}

class TempFile {
public:
    explicit TempFile(const std::string& text) {
        char name[] = "/tmp/accelcal-capture-XXXXXX";
        const int fd = mkstemp(name);
        path_ = name;
        std::ofstream(path_) << text;
        close(fd);
    }
    ~TempFile() { std::remove(path_.c_str()); }
    const std::string& path() const { return path_; }

private:
    std::string path_;
};

TEST(CaptureFormat, LoadCaptureFileReadsJsonAndRecordings) {
    TempFile json(formatCaptureJson(sampleCapture()));
    const auto fromJson = loadCaptureFile(json.path());
    ASSERT_TRUE(fromJson) << fromJson.error().message;
    EXPECT_FALSE(fromJson->fromRecording);
    EXPECT_EQ(fromJson->poses.size(), 2u);

    // A recording: 3 s still, a shake, 3 s still in another orientation.
    std::string csv = "Fs,50\nax,ay,az\n";
    for (int i = 0; i < 150; ++i)
        csv += std::to_string(i % 7) + "," + std::to_string(i % 5) + ",16384\n";
    for (int i = 0; i < 50; ++i)
        csv +=
            std::to_string((i * 7919) % 9000) + ",0," + std::to_string((i * 104729) % 16000) + "\n";
    for (int i = 0; i < 150; ++i)
        csv += "16384," + std::to_string(i % 5) + "," + std::to_string(i % 3) + "\n";
    TempFile recording(csv);
    const auto fromCsv = loadCaptureFile(recording.path());
    ASSERT_TRUE(fromCsv) << fromCsv.error().message;
    EXPECT_TRUE(fromCsv->fromRecording);
    EXPECT_EQ(fromCsv->rateHz, 50);
    EXPECT_EQ(fromCsv->scale, kMpu6050Scale2g);
    ASSERT_EQ(fromCsv->poses.size(), 2u);
    EXPECT_EQ(fromCsv->poses[0].counts.front()[2], 16384);
    EXPECT_EQ(fromCsv->poses[1].counts.back()[0], 16384);
}

TEST(CaptureFormat, LoadCaptureFileReportsMissingFiles) {
    const auto capture = loadCaptureFile("/nonexistent/capture.json");
    ASSERT_FALSE(capture);
    EXPECT_EQ(capture.error().code, -ENOENT);
    EXPECT_NE(capture.error().message.find("/nonexistent/capture.json"), std::string::npos);
}

TEST(CaptureFormat, LoadCaptureFileNamesTheFileOnParseErrors) {
    TempFile bad("Fs,50\nax,ay,az\n1,2\n4,5\n");
    const auto capture = loadCaptureFile(bad.path());
    ASSERT_FALSE(capture);
    EXPECT_NE(capture.error().message.find(bad.path()), std::string::npos);
    EXPECT_NE(capture.error().message.find("line 3"), std::string::npos) << capture.error().message;
}

// Issue 13: one short row made the whole file fail to parse.
TEST(CaptureFormat, CaptureJsonDropsAndCountsShortLongAndNonArrayRows) {
    const auto capture = parseCaptureJson(
        R"({"format":"accelcal-capture/1","scale":0.000598,
            "poses":[{"label":"a","samples":[[1,2,3],[1,2],[1,2,3,4],"row",{"x":1},[[1],2,3],
                                             [4,5,6]]}]})");
    ASSERT_TRUE(capture) << capture.error().message;
    ASSERT_EQ(capture->poses.size(), 1u);
    EXPECT_EQ(capture->poses[0].counts.size(), 2u);
    EXPECT_EQ(capture->poses[0].malformed, 5u);
    EXPECT_EQ(capture->poses[0].counts[1], (std::array<double, 3>{4, 5, 6}));
}

TEST(CaptureFormat, CaptureJsonIgnoresUnknownKeysAtAnyDepth) {
    const auto capture = parseCaptureJson(
        R"({"format":"accelcal-capture/1","extra":{"poses":7,"label":[1]},"scale":0.000598,
            "poses":[{"label":"a","temperature_c":25.5,"meta":{"samples":1},
                      "samples":[[1,2,3]]}]})");
    ASSERT_TRUE(capture) << capture.error().message;
    ASSERT_EQ(capture->poses.size(), 1u);
    EXPECT_EQ(capture->poses[0].label, "a");
    EXPECT_EQ(capture->poses[0].counts.size(), 1u);
}

// Issue 13: bad JSON printed nlohmann's own text ("syntax error while parsing ...").
TEST(CaptureFormat, BadJsonGivesOurMessageNotTheLibrarys) {
    const auto capture = parseCaptureJson("{\"format\": \"accelcal-capture/1\", \"scale\": tru}");
    ASSERT_FALSE(capture);
    EXPECT_NE(capture.error().message.find("not valid JSON at line 1"), std::string::npos)
        << capture.error().message;
    for (const char* library : {"syntax error", "parse_error", "last read", "[json.exception"})
        EXPECT_EQ(capture.error().message.find(library), std::string::npos)
            << capture.error().message;
}

TEST(CaptureFormat, APoseOverTheSampleCapIsRefusedSayingSo) {
    std::string text = R"({"format":"accelcal-capture/1","scale":0.000598,"poses":[{"samples":[)";
    for (size_t i = 0; i <= kMaxPoseSamples; ++i)
        text += i ? ",[1,2,3]" : "[1,2,3]";
    text += "]}]}";
    const auto capture = parseCaptureJson(text);
    ASSERT_FALSE(capture);
    EXPECT_NE(capture.error().message.find("more than 60000 samples"), std::string::npos)
        << capture.error().message;
}

// Issue 26: fit and check hold what the caps allow, never what the file holds.
std::string posesJson(size_t poses, size_t samplesPerPose) {
    std::string text = R"({"format":"accelcal-capture/1","scale":0.000598,"poses":[)";
    for (size_t p = 0; p < poses; ++p) {
        text += p ? ",{\"samples\":[" : "{\"samples\":[";
        for (size_t i = 0; i < samplesPerPose; ++i)
            text += i ? ",[1,2,3]" : "[1,2,3]";
        text += "]}";
    }
    return text + "]}";
}

TEST(CaptureFormat, MorePosesThanTheCapAreRefusedSayingSo) {
    TempFile many(posesJson(kMaxCapturePoses + 1, 1));
    const auto capture = loadCaptureFile(many.path());
    ASSERT_FALSE(capture);
    EXPECT_NE(capture.error().message.find("more than 10000 poses"), std::string::npos)
        << capture.error().message;
    EXPECT_NE(capture.error().message.find(many.path()), std::string::npos);
    EXPECT_TRUE(loadCaptureFile(TempFile(posesJson(kMaxCapturePoses, 1)).path()));
}

TEST(CaptureFormat, MoreSamplesThanTheCapAreRefusedSayingSo) {
    const size_t perPose = kMaxPoseSamples;
    const size_t poses = kMaxCaptureSamples / perPose + 1;
    const auto capture = parseCaptureJson(posesJson(poses, perPose));
    ASSERT_FALSE(capture);
    EXPECT_NE(capture.error().message.find("more than 1000000 samples"), std::string::npos)
        << capture.error().message;
}

TEST(CaptureFormat, ARecordingOverTheSampleCapIsRefusedSayingSo) {
    std::string csv = "Fs,100\nax,ay,az\n";
    csv.reserve(csv.size() + (kMaxCaptureSamples + 1) * 8);
    for (size_t i = 0; i <= kMaxCaptureSamples; ++i)
        csv += "1,2,3\n";
    const auto recording = parseRecording(csv);
    ASSERT_FALSE(recording);
    EXPECT_EQ(recording.error().code, -EFBIG);
    EXPECT_NE(recording.error().message.find("more than 1000000 samples"), std::string::npos)
        << recording.error().message;
}

// Read from the file as it is parsed, a capture is what the text parser
// makes of the same bytes, errors placed at the same line and column.
TEST(CaptureFormat, AJsonFileIsParsedAsItIsReadLikeItsText) {
    const std::string text = formatCaptureJson(sampleCapture());
    const auto fromFile = loadCaptureFile(TempFile(text).path());
    ASSERT_TRUE(fromFile) << fromFile.error().message;
    EXPECT_EQ(formatCaptureJson(*fromFile), text);
    for (const std::string bad : {"{\"format\":\n \"accelcal-capture/1\", \"scale\": tru}",
                                  "{\"format\": \"accelcal-capture/1\",\n\n \"poses\": [",
                                  "{\"format\": \"other/1\", \"scale\": 1, \"poses\": []}"}) {
        TempFile file(bad);
        const auto loaded = loadCaptureFile(file.path());
        const auto parsed = parseCaptureJson(bad);
        ASSERT_FALSE(loaded);
        ASSERT_FALSE(parsed);
        EXPECT_EQ(loaded.error().message, file.path() + ": " + parsed.error().message);
    }
}

// A recording read from its file a block at a time is the recording its
// whole text gives, across every block boundary.
TEST(CaptureFormat, ARecordingFileIsParsedAsItIsReadLikeItsText) {
    std::string text;
    for (int i = 0; i < 20000; ++i) // about 600 KiB: several blocks
        text += fmt::format("{:.4f}   {}  {}\t{} \n{}", i * 0.01, 32768 + i % 13, 32768 - i % 7,
                            49152 + i % 5, i % 997 == 0 ? "\n  \n" : "");
    const auto fromText = parseRecording(text);
    ASSERT_TRUE(fromText) << fromText.error().message;
    TempFile file(text);
    const int fd = open(file.path().c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    const auto fromFile = readRecording(fd);
    close(fd);
    ASSERT_TRUE(fromFile) << fromFile.error().message;
    EXPECT_EQ(fromFile->counts, fromText->counts);
    EXPECT_EQ(fromFile->timesS, fromText->timesS);
    EXPECT_EQ(fromFile->rateHz, fromText->rateHz);
    EXPECT_EQ(fromFile->counts.size(), 20000u);
}

TEST(CaptureFormat, AnEndlessLineInARecordingFileIsRefused) {
    TempFile file("Fs,100\nax,ay,az\n1,2,3\n" + std::string(TextLines::kMaxTextLine + 2, '7'));
    const auto capture = loadCaptureFile(file.path());
    ASSERT_FALSE(capture);
    EXPECT_NE(capture.error().message.find("line 4 is longer than 1024 KiB"), std::string::npos)
        << capture.error().message;
}

// Whatever stands in place of the file, the reader never waits on it.
TEST(CaptureFormat, AFifoOrADirectoryIsRefusedWithoutWaiting) {
    char fifo[] = "/tmp/accelcal-capture-fifo.XXXXXX";
    ASSERT_NE(mkdtemp(fifo), nullptr);
    const std::string path = std::string(fifo) + "/capture.json";
    ASSERT_EQ(mkfifo(path.c_str(), 0600), 0);
    const auto capture = loadCaptureFile(path); // with no writer: a plain open would block
    ASSERT_FALSE(capture);
    EXPECT_NE(capture.error().message.find("a FIFO, not a regular file"), std::string::npos)
        << capture.error().message;
    EXPECT_FALSE(readCaptureFile(path));
    const auto directory = loadCaptureFile(fifo);
    ASSERT_FALSE(directory);
    EXPECT_NE(directory.error().message.find("a directory"), std::string::npos);
    unlink(path.c_str());
    rmdir(fifo);
}

// A capture file is the person's: a link they made to it is followed.
TEST(CaptureFormat, ALinkToACaptureIsFollowed) {
    TempFile json(formatCaptureJson(sampleCapture()));
    const std::string link = json.path() + ".link";
    ASSERT_EQ(symlink(json.path().c_str(), link.c_str()), 0);
    const auto capture = loadCaptureFile(link);
    unlink(link.c_str());
    ASSERT_TRUE(capture) << capture.error().message;
    EXPECT_EQ(capture->poses.size(), 2u);
}

TEST(CaptureFormat, AFileOverTheSizeCapIsRefusedSayingSo) {
    TempFile big(std::string(kMaxCaptureFileBytes + 1, ' '));
    const auto capture = loadCaptureFile(big.path());
    ASSERT_FALSE(capture);
    EXPECT_EQ(capture.error().code, -EFBIG);
    EXPECT_NE(capture.error().message.find("larger than 64 MiB"), std::string::npos)
        << capture.error().message;
}

TEST(CaptureFormat, RecordingDropsAndCountsBadRows) {
    const auto recording =
        parseRecording("Fs,100\nax,ay,az\n1,2,3\n1,2\n1,2,3,4\n1,two,3\n4,5,6\n");
    ASSERT_TRUE(recording) << recording.error().message;
    EXPECT_EQ(recording->counts.size(), 2u);
    EXPECT_EQ(recording->droppedRows, 3u);
    EXPECT_NE(recording->firstDropped.find("line 4: expected 3 fields, found 2"), std::string::npos)
        << recording->firstDropped;
    const auto blanks = parseRecording("0.0 1 2 3\n0.01 1 2\n0.02 1 two 3\n0.03 1 2 3\n");
    ASSERT_TRUE(blanks) << blanks.error().message;
    EXPECT_EQ(blanks->counts.size(), 2u);
    EXPECT_EQ(blanks->droppedRows, 2u);
}

TEST(CaptureFormat, MeansFileReadsOneRowAPoseAndCountsBadRows) {
    const auto means = parseMeans("ax,ay,az\n0.01,0.02,1.0\n-0.99,0,0.01\n0.5,x,1\n0,1\n");
    ASSERT_TRUE(means) << means.error().message;
    EXPECT_TRUE(means->meansOnly);
    EXPECT_FALSE(means->unitsStated);
    ASSERT_EQ(means->poses.size(), 2u);
    EXPECT_EQ(means->poses[1].counts[0], (std::array<double, 3>{-0.99, 0, 0.01}));
    ASSERT_EQ(means->warnings.size(), 1u);
    EXPECT_NE(means->warnings[0].find("dropped 2 rows"), std::string::npos) << means->warnings[0];
    const auto noHeader = parseMeans("1 2 3\n4 5 6\n");
    ASSERT_TRUE(noHeader);
    EXPECT_EQ(noHeader->poses.size(), 2u);
    EXPECT_FALSE(parseMeans("a,b,c\n1,2,3\n"));
}

// Issue 13: untrusted text is never printed raw.
TEST(CaptureFormat, ControlCharactersAreEscapedForPrinting) {
    EXPECT_EQ(escapeControl("+Z up"), "+Z up");
    EXPECT_EQ(escapeControl("caf\u00e9 \u00b0"), "caf\u00e9 \u00b0"); // UTF-8 stays
    EXPECT_EQ(escapeControl("a\x1b]0;owned\x07"
                            "b"),
              "a\\x1b]0;owned\\x07b");
    EXPECT_EQ(escapeControl("one\ntwo\r\t"), "one\\ntwo\\r\\t");
    EXPECT_EQ(escapeControl("\x7f"), "\\x7f");
    EXPECT_EQ(escapeControl("\xc2\x9b"
                            "31m"),
              "\\u009b31m"); // C1 CSI in UTF-8
    EXPECT_FALSE(hasControl("plain text, 9.81 m/s^2"));
    EXPECT_TRUE(hasControl(std::string("nul\0", 4)));
}

} // namespace
} // namespace accel

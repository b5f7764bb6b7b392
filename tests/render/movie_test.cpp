// movie.mp4 from a folder of frames, checked by an independent reader (ffprobe / ffmpeg of the
// Debian ffmpeg package): H.264, yuv420p, even size, every frame in order, the index first.
#include "render/movie.h"

#include "render/child_process.h"
#include "core/config/schema.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {

/// `count` frames of an odd size (121 x 91), a black square moving right by 6 px per frame.
void write_frames(const fs::path& dir, int count) {
  for (int i = 0; i < count; ++i) {
    render::Image image(121, 91);
    image.fill({10 + 6 * i, 30, 20, 20}, render::kBlack);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", i);
    render::write_png(dir / name, image);
  }
}

/// Runs ffprobe on the movie: key=value lines of the first video stream.
std::map<std::string, std::string> probe(const fs::path& movie) {
  const auto out = movie.parent_path() / "probe.txt";
  render::ChildRequest r;
  r.argv = {render::find_program("ffprobe"), "-v", "error", "-select_streams", "v:0", "-count_frames",
            "-show_entries", "stream=codec_name,pix_fmt,width,height,nb_read_frames,r_frame_rate",
            "-of", "default=noprint_wrappers=1", movie.string()};
  r.stdout_file = out;
  REQUIRE_FALSE(r.argv[0].empty());  // ffprobe comes with ffmpeg (scripts/install-deps.sh)
  REQUIRE(render::run_child(r).succeeded());
  std::map<std::string, std::string> fields;
  std::ifstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (auto eq = line.find('='); eq != std::string::npos) fields[line.substr(0, eq)] = line.substr(eq + 1);
  return fields;
}

/// Frame `n` of the movie decoded back to PNG by ffmpeg.
render::Image decoded_frame(const fs::path& movie, int n) {
  const auto png = movie.parent_path() / ("decoded_" + std::to_string(n) + ".png");
  render::ChildRequest r;
  r.argv = {render::find_program("ffmpeg"), "-v", "error", "-y", "-i", movie.string(), "-vf",
            "select=eq(n\\," + std::to_string(n) + ")", "-vsync", "0", "-frames:v", "1", png.string()};
  REQUIRE(render::run_child(r).succeeded());
  return render::read_png(png).image;
}

/// The top-level MP4 box types in file order.
std::vector<std::string> mp4_boxes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<std::string> boxes;
  unsigned char header[8];
  while (in.read(reinterpret_cast<char*>(header), 8)) {
    std::uint64_t size = (std::uint64_t(header[0]) << 24) | (header[1] << 16) | (header[2] << 8) | header[3];
    boxes.emplace_back(reinterpret_cast<char*>(header + 4), 4);
    if (size == 1) {  // 64-bit size follows
      unsigned char big[8];
      in.read(reinterpret_cast<char*>(big), 8);
      size = 0;
      for (unsigned char b : big) size = (size << 8) | b;
      in.seekg(static_cast<std::streamoff>(size - 16), std::ios::cur);
    } else {
      if (size < 8) break;
      in.seekg(static_cast<std::streamoff>(size - 8), std::ios::cur);
    }
  }
  return boxes;
}

size_t index_of(const std::vector<std::string>& v, const std::string& x) {
  return static_cast<size_t>(std::find(v.begin(), v.end(), x) - v.begin());
}

}  // namespace

TEST_CASE("ffmpeg's fixed arguments: H.264, yuv420p, faststart, even sizes", "[movie]") {
  const auto args = render::ffmpeg_arguments(12, "/x/movie.mp4.tmp");
  auto after = [&](const std::string& option) {
    const size_t i = index_of(args, option);
    return i + 1 < args.size() ? args[i + 1] : std::string("(missing)");
  };
  CHECK(after("-c:v") == "libx264");
  CHECK(after("-preset") == "veryfast");
  CHECK(after("-crf") == "20");
  CHECK(after("-pix_fmt") == "yuv420p");
  CHECK(after("-movflags") == "+faststart");
  CHECK(after("-framerate") == "12");
  CHECK(after("-vf") == "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white");
  CHECK(after("-f") == "mp4");
  CHECK(args.back() == "/x/movie.mp4.tmp");
}

TEST_CASE("a movie of odd-sized frames: every frame, in order, padded to even size", "[movie]") {
  const auto dir = test::scratch_dir("movie_ok");
  write_frames(dir / "frames", 12);
  render::MovieOptions options;
  options.fps = 6;
  const auto result = render::encode_movie(dir / "frames", dir / "movie.mp4", options);
  INFO(result.reason);
  REQUIRE(result.made);
  CHECK(result.frames == 12);
  CHECK(result.bytes == fs::file_size(dir / "movie.mp4"));
  CHECK(result.summary().rfind("movie.mp4: 12 frames at 6 fps, ", 0) == 0);
  CHECK_FALSE(fs::exists(dir / "movie.mp4.tmp"));
  CHECK_FALSE(fs::exists(dir / ".movie.mp4.ffmpeg-log"));

  const auto boxes = mp4_boxes(dir / "movie.mp4");
  REQUIRE(boxes.size() >= 3);
  CHECK(boxes.front() == "ftyp");
  CHECK(index_of(boxes, "moov") < index_of(boxes, "mdat"));  // +faststart: index first

  const auto info = probe(dir / "movie.mp4");
  CHECK(info.at("codec_name") == "h264");
  CHECK(info.at("pix_fmt") == "yuv420p");
  CHECK(info.at("width") == "122");
  CHECK(info.at("height") == "92");
  CHECK(info.at("nb_read_frames") == "12");
  CHECK(info.at("r_frame_rate") == "6/1");

  // frame 7's square is where frame 7 put it: x 52..72, y 30..50 (top-left kept by the padding)
  const auto frame7 = decoded_frame(dir / "movie.mp4", 7);
  const auto ink = test::ink(frame7, {0, 0, frame7.width(), frame7.height()}, render::kWhite);
  CHECK(ink.cx == Approx(62.0).margin(1.5));
  CHECK(ink.cy == Approx(40.0).margin(1.5));
  CHECK(ink.weight == Approx(400.0).epsilon(0.15));
}

TEST_CASE("no movie, with the reason, when ffmpeg is missing or fails", "[movie]") {
  const auto dir = test::scratch_dir("movie_fail");
  write_frames(dir / "frames", 3);

  render::MovieOptions missing;
  missing.ffmpeg = "sphdrop-no-such-ffmpeg";
  auto r = render::encode_movie(dir / "frames", dir / "movie.mp4", missing);
  CHECK_FALSE(r.made);
  CHECK(r.reason == "the program 'sphdrop-no-such-ffmpeg' was not found on PATH (Debian package ffmpeg)");
  CHECK(r.summary().rfind("no movie: ", 0) == 0);

  render::MovieOptions failing;
  failing.ffmpeg = "/bin/false";
  r = render::encode_movie(dir / "frames", dir / "movie.mp4", failing);
  CHECK_FALSE(r.made);
  CHECK(r.reason == "ffmpeg exited with status 1");

  // a program that writes an error and a partial file, then fails: its words, no file left
  std::ofstream(dir / "fake-ffmpeg") << "#!/bin/sh\nfor a; do last=$a; done\necho partial > \"$last\"\n"
                                        "echo 'Unknown encoder libx264' >&2\nexit 1\n";
  fs::permissions(dir / "fake-ffmpeg", fs::perms::owner_all);
  render::MovieOptions fake;
  fake.ffmpeg = (dir / "fake-ffmpeg").string();
  r = render::encode_movie(dir / "frames", dir / "movie.mp4", fake);
  CHECK(r.reason == "ffmpeg exited with status 1: Unknown encoder libx264");

  std::ofstream(dir / "slow-ffmpeg") << "#!/bin/sh\nexec sleep 30\n";
  fs::permissions(dir / "slow-ffmpeg", fs::perms::owner_all);
  render::MovieOptions slow;
  slow.ffmpeg = (dir / "slow-ffmpeg").string();
  slow.timeout_seconds = 0.3;
  r = render::encode_movie(dir / "frames", dir / "movie.mp4", slow);
  CHECK(r.reason == "ffmpeg ran over 0.3 s and was stopped");

  for (const char* left : {"movie.mp4", "movie.mp4.tmp", ".movie.mp4.ffmpeg-log"}) {
    INFO(left);
    CHECK_FALSE(fs::exists(dir / left));
  }
}

TEST_CASE("no movie without frames; fps is checked", "[movie]") {
  const auto dir = test::scratch_dir("movie_empty");
  fs::create_directories(dir / "frames");
  std::ofstream(dir / "frames" / "frame_x.png") << "not a frame name";
  CHECK(render::list_frames(dir / "frames").empty());
  const auto r = render::encode_movie(dir / "frames", dir / "movie.mp4");
  CHECK_FALSE(r.made);
  CHECK(r.reason == "no frame_*.png in frames");
  render::MovieOptions bad;
  bad.fps = 0;
  CHECK_THROWS_WITH(render::encode_movie(dir / "frames", dir / "movie.mp4", bad),
                    "fps: 0 must be 1..120");
}

TEST_CASE("a run's movie: its own frames, or re-rendered with other options", "[movie]") {
  const auto run = test::scratch_dir("movie_run");
  test::write_synthetic_run(run, config::json::object(), 4, 30.0);
  render::RunMovieRequest request;
  request.run = run;

  // no frames yet: drawn from the 4 snapshots into a scratch folder, which goes afterwards
  auto r = render::make_run_movie(request);
  INFO(r.reason);
  REQUIRE(r.made);
  CHECK(r.file == fs::absolute(run / "movie.mp4"));
  CHECK(r.frames == 4);
  CHECK(r.fps == 10);
  CHECK_FALSE(fs::exists(run / "frames"));
  for (const auto& entry : fs::directory_iterator(run))
    CHECK(entry.path().filename().string().rfind(".movie-frames", 0) != 0);

  // other options: another file name, the run's movie stays
  request.overrides = {"output.frame.style=field", "output.frame.color_by=temperature",
                       "output.frame.width=161", "output.frame.height=121"};
  request.fps = 2;
  r = render::make_run_movie(request);
  REQUIRE(r.made);
  CHECK(r.file.filename() == "movie-field-temperature.mp4");
  CHECK(probe(r.file).at("width") == "162");
  CHECK(probe(r.file).at("r_frame_rate") == "2/1");
  CHECK(fs::exists(run / "movie.mp4"));

  request.overrides = {"kernel.adke.k=2"};
  CHECK_THROWS_AS(render::make_run_movie(request), config::ConfigError);
}

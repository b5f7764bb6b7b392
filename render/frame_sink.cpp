#include "render/frame_sink.h"

#include "render/font.h"
#include "render/frame_writer.h"
#include "render/movie.h"
#include "render/run_plots.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

namespace sphdrop::render {

long frame_index(long step, long frame_every) {
  if (frame_every <= 0) return 0;
  return (std::max(step, 0L) + frame_every - 1) / frame_every;
}

namespace {

class PngFrameSink final : public FrameSink {
 public:
  explicit PngFrameSink(const RunConfig& config)
      : options_(config.output.frame),
        frame_every_(config.output.frame_every),
        movie_(config.output.movie),
        movie_fps_(config.output.movie_fps) {
    FrameWriter check(options_, {});  // validates the options and the font before any run
  }

  void frame(const FrameData& frame, const std::filesystem::path& out_dir) override {
    if (!writer_ || dir_ != out_dir) {
      writer_.emplace(options_, out_dir / "frames");
      dir_ = out_dir;
    }
    writer_->write(frame, frame_index(frame.step, frame_every_));
  }

  void finish(const std::filesystem::path& out_dir) override {
    if (!font_) font_.emplace();
    write_run_plots(out_dir, *font_);
    if (!movie_) return;
    MovieOptions movie;
    movie.fps = movie_fps_;
    const MovieResult made = encode_movie(out_dir / "frames", out_dir / "movie.mp4", movie);
    notes_.push_back(made.summary());
  }

  std::vector<std::string> notes() const override { return notes_; }

 private:
  FrameOptions options_;
  long frame_every_;
  bool movie_;
  int movie_fps_;
  std::vector<std::string> notes_;
  std::filesystem::path dir_;
  std::optional<FrameWriter> writer_;
  std::optional<Font> font_;
};

}  // namespace

std::unique_ptr<FrameSink> make_frame_sink(const RunConfig& config) {
  if (!config.output.frames) return nullptr;
  return std::make_unique<PngFrameSink>(config);
}

}  // namespace sphdrop::render

#include "render/frame_sink.h"

#include "render/font.h"
#include "render/frame_writer.h"
#include "render/run_plots.h"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphdrop::render {

long frame_index(long step, long frame_every) {
  if (frame_every <= 0) return 0;
  return (std::max(step, 0L) + frame_every - 1) / frame_every;
}

namespace {

class PngFrameSink final : public FrameSink {
 public:
  explicit PngFrameSink(const RunConfig& config)
      : options_(config.output.frame), frame_every_(config.output.frame_every) {
    FrameWriter check(options_, {});  // validates the options and the font before any run
  }

  void frame(const FrameData& frame, const std::filesystem::path& out_dir) override {
    if (!writer_ || dir_ != out_dir) {
      writer_.emplace(options_, out_dir / "frames");
      dir_ = out_dir;
    }
    const auto path = writer_->write(frame, frame_index(frame.step, frame_every_));
    written_.push_back("frames/" + path.filename().string());
    if (!state_listed_ && std::filesystem::exists(frame_state_path(out_dir / "frames"))) {
      written_.push_back("frames/" + frame_state_path(out_dir / "frames").filename().string());
      state_listed_ = true;
    }
  }

  void finish(const std::filesystem::path& out_dir) override {
    if (!font_) font_.emplace();
    write_run_plots(out_dir, *font_);
    written_.insert(written_.end(), {"energy.png", "shape.png"});
  }

  std::vector<std::string> take_written() override {
    std::vector<std::string> out;
    out.swap(written_);
    return out;
  }

 private:
  FrameOptions options_;
  long frame_every_;
  std::filesystem::path dir_;
  std::optional<FrameWriter> writer_;
  std::optional<Font> font_;
  std::vector<std::string> written_;  // since the last take_written()
  bool state_listed_ = false;
};

}  // namespace

std::unique_ptr<FrameSink> make_frame_sink(const RunConfig& config) {
  if (!config.output.frames) return nullptr;
  return std::make_unique<PngFrameSink>(config);
}

}  // namespace sphdrop::render

#include "render/frame_sink.h"

#include "core/parallel.h"

#include "render/font.h"
#include "render/frame_writer.h"
#include "render/movie.h"
#include "render/run_plots.h"
#include "render/sheet.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace sphdrop::render {

long frame_index(long step, long frame_every) {
  if (frame_every <= 0) return 0;
  return (std::max(step, 0L) + frame_every - 1) / frame_every;
}

namespace {

constexpr size_t kMaxQueuedFrames = 2;

/// The kernel caption of a run, or none for a configuration without the kernel keys.
std::string caption_of(const RunConfig& config) {
  try {
    return kernel_caption(config.normalised);
  } catch (const std::exception&) {
    return "";
  }
}

class PngFrameSink final : public FrameSink {
 public:
  explicit PngFrameSink(const RunConfig& config)
      : options_(config.output.frame),
        frame_every_(config.output.frame_every),
        caption_(caption_of(config)),
        movie_(config.output.movie),
        movie_fps_(config.output.movie_fps) {
    FrameWriter check(options_, {});  // validates the options and the font before any run
  }

  ~PngFrameSink() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  void frame(const FrameData& frame, const std::filesystem::path& out_dir) override {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return queue_.size() < kMaxQueuedFrames || error_; });
    rethrow_locked();
    queue_.push_back({frame, out_dir, frame_index(frame.step, frame_every_)});
    if (!thread_.joinable()) thread_ = std::thread(&PngFrameSink::draw_frames, this);
    lock.unlock();
    changed_.notify_all();
    // With the run's threads on every core, the drawing thread would take a core from one of
    // them, and the other would wait for it at the next barrier: the run waits for the frame
    // instead (130 paper frames on 2 threads and 2 cores: 1.2 s beside the run, 0.9 s waited
    // for). An error is still thrown by the next call.
    if (!core_beside_team()) {
      lock.lock();
      wait_until_drawn(lock);
    }
  }

  void finish(const std::filesystem::path& out_dir) override {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wait_until_drawn(lock);
      rethrow_locked();
    }
    if (!font_) font_.emplace();
    write_run_plots(out_dir, *font_);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      written_.insert(written_.end(), {"energy.png", "shape.png"});
    }
    if (!movie_) return;
    MovieOptions movie;
    movie.fps = movie_fps_;
    const MovieResult made = encode_movie(out_dir / "frames", out_dir / "movie.mp4", movie);
    notes_.push_back(made.summary());
    if (made.made) {
      std::lock_guard<std::mutex> lock(mutex_);
      written_.push_back("movie.mp4");
    }
  }

  std::vector<std::string> take_written() override {
    std::vector<std::string> out;
    std::lock_guard<std::mutex> lock(mutex_);
    out.swap(written_);
    return out;
  }

  std::vector<std::string> notes() const override { return notes_; }

 private:
  struct Job {
    FrameData frame;
    std::filesystem::path out_dir;
    long index;
  };

  /// Until every queued frame is written, or drawing failed (lock held).
  void wait_until_drawn(std::unique_lock<std::mutex>& lock) {
    changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
  }

  void rethrow_locked() {
    if (error_) std::rethrow_exception(error_);
  }

  /// The drawing thread: paints queued frames in order until told to stop and the queue is
  /// empty, or until a frame fails.
  void draw_frames() {
    std::optional<FrameWriter> writer;  // lives and dies on this thread with its GL context
    std::filesystem::path dir;
    while (true) {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty() || stopping_; });
      if (queue_.empty()) return;
      Job job = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
      lock.unlock();
      changed_.notify_all();
      try {
        if (!writer || dir != job.out_dir) {
          writer.emplace(options_, job.out_dir / "frames");
          writer->set_caption(caption_);
          dir = job.out_dir;
        }
        const auto path = writer->write(job.frame, job.index);
        const auto state = frame_state_path(job.out_dir / "frames");
        const bool list_state = !state_listed_ && std::filesystem::exists(state);
        lock.lock();
        written_.push_back("frames/" + path.filename().string());
        if (list_state) written_.push_back("frames/" + state.filename().string()), state_listed_ = true;
        lock.unlock();
      } catch (...) {
        if (!lock.owns_lock()) lock.lock();
        error_ = std::current_exception();
        queue_.clear();
        busy_ = false;
        lock.unlock();
        changed_.notify_all();
        return;
      }
      lock.lock();
      busy_ = false;
      lock.unlock();
      changed_.notify_all();
    }
  }

  FrameOptions options_;
  long frame_every_;
  std::string caption_;
  bool movie_;
  int movie_fps_;
  std::vector<std::string> notes_;  // of finish(), on the caller's thread
  std::optional<Font> font_;  // for the plots, on the caller's thread

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  bool busy_ = false, stopping_ = false;
  std::exception_ptr error_;
  std::vector<std::string> written_;  // since the last take_written()
  bool state_listed_ = false;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<FrameSink> make_frame_sink(const RunConfig& config) {
  if (!config.output.frames) return nullptr;
  return std::make_unique<PngFrameSink>(config);
}

}  // namespace sphdrop::render

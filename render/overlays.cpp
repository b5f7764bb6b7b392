#include "render/overlays.h"

#include "core/analysis/analysis.h"
#include "render/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace sphdrop::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> masses(const FrameData& frame) {
  const auto it = frame.fields.find("mass");
  if (it != frame.fields.end() && it->second.size() == frame.size()) return it->second;
  return std::vector<double>(frame.size(), 1.0);
}

const std::vector<double>& field_of(const FrameData& frame, const std::string& name,
                                    const std::string& option) {
  const auto it = frame.fields.find(name);
  if (it == frame.fields.end() || it->second.size() != frame.size())
    throw std::invalid_argument("output.frame.overlay." + option + ": the frame has no field '" +
                                name + "' for its " + std::to_string(frame.size()) + " particles");
  return it->second;
}

std::string fixed(double v, int decimals) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return typographic_minus(buffer);
}

/// Three significant digits, for a/b and lengths.
std::string short_value(double v) {
  const int decimals = std::clamp(2 - static_cast<int>(std::floor(std::log10(std::max(std::fabs(v), 1e-12)))), 0, 6);
  return fixed(v, decimals);
}

void draw_smoothing_circles(Canvas& canvas, const FrameSpec& spec, const FrameData& frame,
                            const PlotMapping& m, PlotNotes& notes) {
  const int fs = notes.font_px();
  const auto& h = field_of(frame, "smoothing_length", "smoothing_length");
  std::vector<size_t> which;
  if (spec.overlays.smoothing == Overlays::Circles::All) {
    which.resize(frame.size());
    std::iota(which.begin(), which.end(), size_t{0});
  } else {
    which = spread_sample(frame);
  }
  const double ppu = m.pixels_per_unit_x();
  std::vector<Ring> rings;
  for (size_t i : which) rings.push_back({m.px(frame.x[i]), m.py(frame.y[i]), h[i] * ppu});
  canvas.rings(rings, std::max(1.0, fs / 16.0), kSmoothingColour, m.rect);
  notes.text(PlotNotes::BottomLeft, "circles: smoothing length h", kSmoothingColour);
}

/// Arrows from (x0, y0) by (dx, dy) pixels: the shafts as one broken polyline, heads as triangles.
void draw_arrows(Canvas& canvas, const std::vector<std::array<double, 4>>& arrows, double width,
                 Rgb colour, const PixelRect& clip) {
  std::vector<double> px, py;
  std::vector<Triangle> heads;
  for (const auto& [x0, y0, dx, dy] : arrows) {
    const double length = std::hypot(dx, dy);
    if (!(length >= 0.5)) continue;
    const double ux = dx / length, uy = dy / length;
    const double head = std::min(0.45 * length, 3.0 * width + 2.0), half = 0.45 * head;
    const double bx = x0 + dx - ux * head, by = y0 + dy - uy * head;  // base of the head
    px.insert(px.end(), {x0, bx, NAN});
    py.insert(py.end(), {y0, by, NAN});
    heads.push_back({x0 + dx, y0 + dy, bx - uy * half, by + ux * half, bx + uy * half, by - ux * half});
  }
  canvas.polyline(px, py, width, colour, clip);
  canvas.triangles(heads, colour, clip);
}

void draw_velocity(Canvas& canvas, const FrameData& frame, const PlotMapping& m, PlotNotes& notes) {
  const int fs = notes.font_px();
  const auto it = frame.vectors.find("velocity");
  if (it == frame.vectors.end() || it->second.size() != 3 * frame.size())
    throw std::invalid_argument("output.frame.overlay.velocity: the frame has no velocities");
  const std::vector<double>& v = it->second;
  const double speed = key_speed(frame);
  const double width = std::max(1.0, fs / 14.0);
  if (!(speed > 0)) {
    notes.text(PlotNotes::BottomRight, "v = 0", kArrowColour);
    return;
  }
  // The 95th-percentile speed spans 5 % of the plot width; the key is the round speed near it.
  // Arrows of more than kArrowCap times the key's length are drawn at that length.
  const double per_speed = 0.05 * m.rect.w / speed;
  const double cap = kArrowCap * speed * per_speed;
  const size_t stride = std::max<size_t>(1, frame.size() / 4000);
  std::vector<std::array<double, 4>> arrows;
  bool capped = false;
  for (size_t i = 0; i < frame.size(); i += stride) {
    double dx = v[3 * i] * per_speed, dy = -v[3 * i + 1] * per_speed;
    const double length = std::hypot(dx, dy);
    if (length > cap) dx *= cap / length, dy *= cap / length, capped = true;
    arrows.push_back({m.px(frame.x[i]), m.py(frame.y[i]), dx, dy});
  }
  draw_arrows(canvas, arrows, width, kArrowColour, m.rect);
  // The key, bottom-right: an arrow of the key speed and its value.
  const double length = speed * per_speed;
  const std::string label = "|v| = " + format_tick(speed, speed) +
                            (capped ? " (longest shown at " + fixed(kArrowCap, 0) + "×)" : "");
  const int pad = notes.pad();
  const PixelRect text = canvas.text_box(label, fs, 0, 0, {});
  const int box_w = static_cast<int>(std::ceil(length)) + text.w + 3 * pad, box_h = text.h + 2 * pad;
  const PixelRect box = notes.reserve(PlotNotes::BottomRight, box_w, box_h);
  const double ay = box.y + box.h / 2.0;
  draw_arrows(canvas, {{box.x + pad + 0.0, ay, length, 0.0}}, width, kArrowColour, box);
  canvas.text(label, fs, box.right() - pad, box.y + box.h / 2, {1.0, 0.5}, kArrowColour);
}

void draw_ellipse(Canvas& canvas, const FrameData& frame, const PlotMapping& m, PlotNotes& notes) {
  const int fs = notes.font_px();
  const InertiaEllipse e = inertia_ellipse(frame);
  std::vector<double> px, py;
  const double ca = std::cos(e.angle), sa = std::sin(e.angle);
  constexpr int kPoints = 256;
  for (int k = 0; k <= kPoints; ++k) {
    const double t = 2.0 * kPi * k / kPoints;
    const double u = e.a * std::cos(t), v = e.b * std::sin(t);
    px.push_back(m.px(e.cx + u * ca - v * sa));
    py.push_back(m.py(e.cy + u * sa + v * ca));
  }
  const double width = std::max(1.5, fs / 9.0);
  canvas.polyline(px, py, width, kEllipseColour, m.rect);
  // The axes as thin lines through the centre.
  std::vector<double> ax, ay;
  for (const auto& [u, v] : {std::pair{e.a, 0.0}, std::pair{0.0, e.b}}) {
    ax.insert(ax.end(), {m.px(e.cx - u * ca + v * sa), m.px(e.cx + u * ca - v * sa), NAN});
    ay.insert(ay.end(), {m.py(e.cy - u * sa - v * ca), m.py(e.cy + u * sa + v * ca), NAN});
  }
  canvas.polyline(ax, ay, std::max(1.0, width / 2), kEllipseColour, m.rect);
  notes.text(PlotNotes::TopRight,
             "a = " + short_value(e.a) + ", b = " + short_value(e.b) + ", a/b = " + fixed(e.a / e.b, 3),
             kEllipseColour);
}

void draw_interface(Canvas& canvas, const FrameSpec& spec, const FrameData& frame,
                    const PlotMapping& m, PlotNotes& notes) {
  const int fs = notes.font_px();
  const double bulk = bulk_density(frame);
  if (spec.field) {  // the discs keep their field colour: ring the interface ones
    const auto mask = interface_mask(frame);
    const double r = std::max(spec.radius * m.pixels_per_unit_x(), 0.5) + 1.0;
    std::vector<Ring> rings;
    for (size_t i = 0; i < frame.size(); ++i)
      if (mask[i]) rings.push_back({m.px(frame.x[i]), m.py(frame.y[i]), r});
    canvas.rings(rings, std::max(1.5, fs / 10.0), kInterfaceColour, m.rect);
  }
  notes.text(PlotNotes::BottomLeft,
             "interface: \u03C1 < " + short_value(kInterfaceFraction * bulk) + " (" +
                 fixed(kInterfaceFraction, 2) + " \u03C1_bulk)",
             kInterfaceColour);
}

}  // namespace

InertiaEllipse inertia_ellipse(const FrameData& frame) {
  if (frame.size() == 0) throw std::invalid_argument("inertia ellipse: no particles");
  const std::vector<double> m = masses(frame);
  const analysis::Shape s = analysis::shape(frame.x, frame.y, m);
  const double total = std::accumulate(m.begin(), m.end(), 0.0);
  const double xx = s.ixx / total, yy = s.iyy / total, xy = s.ixy / total;
  const double mean = 0.5 * (xx + yy), spread = std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy);
  InertiaEllipse e;
  e.cx = s.cx;
  e.cy = s.cy;
  e.a = 2.0 * std::sqrt(std::max(mean + spread, 0.0));
  e.b = 2.0 * std::sqrt(std::max(mean - spread, 0.0));
  e.angle = 0.5 * std::atan2(2.0 * xy, xx - yy);
  return e;
}

double bulk_density(const FrameData& frame) {
  const auto& rho = field_of(frame, "density", "interface");
  const std::vector<double> m = masses(frame);
  const InertiaEllipse e = inertia_ellipse(frame);
  double r2 = 0, total = 0;
  for (size_t i = 0; i < frame.size(); ++i) {
    r2 += m[i] * (std::pow(frame.x[i] - e.cx, 2) + std::pow(frame.y[i] - e.cy, 2));
    total += m[i];
  }
  const double half_radius = 0.5 * std::sqrt(2.0 * r2 / total);
  double sum = 0;
  int count = 0;
  for (size_t i = 0; i < frame.size(); ++i)
    if (std::hypot(frame.x[i] - e.cx, frame.y[i] - e.cy) < half_radius) sum += rho[i], ++count;
  if (count == 0)
    throw std::invalid_argument("output.frame.overlay.interface: no particle inside half the drop's radius");
  return sum / count;
}

std::vector<unsigned char> interface_mask(const FrameData& frame, double fraction) {
  const auto& rho = field_of(frame, "density", "interface");
  const double threshold = fraction * bulk_density(frame);
  std::vector<unsigned char> mask(frame.size());
  for (size_t i = 0; i < frame.size(); ++i) mask[i] = rho[i] < threshold;
  return mask;
}

std::vector<size_t> spread_sample(const FrameData& frame, int count) {
  if (frame.size() == 0) return {};
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (size_t i = 0; i < frame.size(); ++i) {
    x0 = std::min(x0, frame.x[i]), x1 = std::max(x1, frame.x[i]);
    y0 = std::min(y0, frame.y[i]), y1 = std::max(y1, frame.y[i]);
  }
  const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(count))));
  std::vector<size_t> picks;
  for (int gy = 0; gy < side; ++gy)
    for (int gx = 0; gx < side; ++gx) {
      const double px = x0 + (x1 - x0) * (gx + 0.5) / side, py = y0 + (y1 - y0) * (gy + 0.5) / side;
      size_t best = 0;
      double best_d = INFINITY;
      for (size_t i = 0; i < frame.size(); ++i) {
        const double d = std::pow(frame.x[i] - px, 2) + std::pow(frame.y[i] - py, 2);
        if (d < best_d) best_d = d, best = i;
      }
      if (std::find(picks.begin(), picks.end(), best) == picks.end()) picks.push_back(best);
    }
  return picks;
}

double key_speed(const FrameData& frame) {
  std::vector<double> speeds;
  const auto it = frame.vectors.find("velocity");
  if (it == frame.vectors.end() || it->second.size() != 3 * frame.size()) return 0;
  const std::vector<double>& v = it->second;
  for (size_t i = 0; i < frame.size(); ++i) {
    const double s = std::hypot(v[3 * i], v[3 * i + 1]);
    if (std::isfinite(s)) speeds.push_back(s);
  }
  if (speeds.empty()) return 0;
  const size_t k = std::min(speeds.size() - 1, static_cast<size_t>(0.95 * speeds.size()));
  std::nth_element(speeds.begin(), speeds.begin() + static_cast<long>(k), speeds.end());
  const double reference = speeds[k];
  if (!(reference > 0)) return 0;
  // The largest 1, 2 or 5 x 10^n not above the reference.
  const double magnitude = std::pow(10.0, std::floor(std::log10(reference)));
  for (double step : {5.0, 2.0, 1.0})
    if (step * magnitude <= reference * (1 + 1e-12)) return step * magnitude;
  return magnitude;
}

PlotNotes::PlotNotes(Canvas& canvas, const PixelRect& plot, int font_px)
    : canvas_(canvas), plot_(plot), font_px_(font_px), pad_(std::max(3, font_px / 3)) {}

PixelRect PlotNotes::reserve(Corner corner, int w, int h) {
  const bool right = corner == TopRight || corner == BottomRight;
  const bool bottom = corner == BottomLeft || corner == BottomRight;
  PixelRect box{right ? plot_.right() - pad_ - w : plot_.x + pad_,
                bottom ? plot_.bottom() - pad_ - h : plot_.y + pad_, w, h};
  auto overlaps = [&](const PixelRect& a) {
    for (const PixelRect& b : taken_)
      if (a.x < b.right() && b.x < a.right() && a.y < b.bottom() && b.y < a.bottom()) return true;
    return false;
  };
  for (int tries = 0; tries < 64 && overlaps(box); ++tries) box.y += bottom ? -(h / 2 + 1) : h / 2 + 1;
  taken_.push_back(box);
  canvas_.fill(box, kWhite);
  return box;
}

void PlotNotes::text(Corner corner, const std::string& text, Rgb colour) {
  pending_.push_back({corner, text, colour});
}

void PlotNotes::flush() {
  for (const Pending& p : pending_) {
    const PixelRect size = canvas_.text_box(p.text, font_px_, 0, 0, {});
    const PixelRect box = reserve(p.corner, size.w + 2 * pad_, size.h + pad_);
    canvas_.text(p.text, font_px_, box.x + pad_, box.y + pad_ / 2, {0.0, 0.0}, p.colour);
  }
  pending_.clear();
}

void draw_overlays(Canvas& canvas, const FrameSpec& spec, const FrameData& frame,
                   const PlotMapping& mapping, PlotNotes& notes) {
  const Overlays& o = spec.overlays;
  if (!o.any() || frame.size() == 0) return;
  if (o.smoothing != Overlays::Circles::Off) draw_smoothing_circles(canvas, spec, frame, mapping, notes);
  if (o.interface) draw_interface(canvas, spec, frame, mapping, notes);
  if (o.ellipse) draw_ellipse(canvas, frame, mapping, notes);
  if (o.velocity) draw_velocity(canvas, frame, mapping, notes);
  notes.flush();
}

}  // namespace sphdrop::render

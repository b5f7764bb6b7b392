#include "render/frame_painter.h"

#include "render/axes.h"
#include "render/colormap.h"
#include "render/ticks.h"

#include <algorithm>
#include <stdexcept>

namespace sphdrop::render {

std::vector<Rgb> disc_colours(const FrameSpec& spec, const FrameData& frame) {
  if (!spec.field) return {kBlack};
  const auto it = frame.fields.find(spec.color_by);
  if (it == frame.fields.end()) {
    std::string have;
    for (const auto& [name, values] : frame.fields) have += (have.empty() ? "" : ", ") + name;
    throw std::invalid_argument("output.frame.color_by: the frame has no field '" + spec.color_by +
                                "' (it has " + (have.empty() ? "none" : have) + ")");
  }
  const auto& values = it->second;
  if (values.size() != frame.size())
    throw std::invalid_argument("output.frame.color_by: field '" + spec.color_by + "' has " +
                                std::to_string(values.size()) + " values for " +
                                std::to_string(frame.size()) + " particles");
  const Colormap map = Colormap::named(spec.colormap);
  std::vector<Rgb> colours(values.size());
  for (size_t i = 0; i < values.size(); ++i)
    colours[i] = map.at(values[i], spec.limits[0], spec.limits[1]);
  if (colours.empty()) colours.push_back(kBlack);
  return colours;
}

DiscScene disc_scene(const FrameSpec& spec, const FrameLayout& layout, const FrameData& frame) {
  if (frame.x.size() != frame.y.size())
    throw std::invalid_argument("frame at step " + std::to_string(frame.step) + " has " +
                                std::to_string(frame.x.size()) + " x but " +
                                std::to_string(frame.y.size()) + " y positions");
  DiscScene scene;
  scene.width = spec.width;
  scene.height = spec.height;
  scene.mapping = {spec.view, layout.plot};
  scene.background = kWhite;
  scene.radius = spec.radius;
  scene.x = frame.x;
  scene.y = frame.y;
  scene.colours = disc_colours(spec, frame);
  return scene;
}

std::string time_label(double time) { return "t = " + format_time(time); }

void draw_colour_bar(Image& image, Font& font, const PixelRect& bar, const FrameSpec& spec,
                     int font_px) {
  const Colormap map = Colormap::named(spec.colormap);
  for (int row = 0; row < bar.h; ++row) {
    const double t = 1.0 - (row + 0.5) / bar.h;  // top = high end
    image.fill({bar.x, bar.y + row, bar.w, 1}, map.at(t));
  }
  draw_frame(image, bar, 1, kBlack);
  const int tick = std::max(3, font_px / 3);
  const double lo = spec.limits[0], hi = spec.limits[1];
  int labels_right = bar.right() + 1 + tick;
  for (const Tick& t : linear_ticks(lo, hi, 5)) {
    const int row = axis_pixel_y(bar, (t.value - lo) / (hi - lo));
    image.fill({bar.right() + 1, row, tick, 1}, kBlack);
    const PixelRect box = font.draw(image, t.label, font_px, bar.right() + 1 + tick + font_px / 4,
                                    row, {0.0, 0.5}, kBlack);
    labels_right = std::max(labels_right, box.right());
  }
  draw_mask(image, rotated_ccw(font.render(field_label(spec.color_by), font_px)),
            labels_right + font_px / 3, bar.y + bar.h / 2, {0.0, 0.5}, kBlack);
}

Image paint_frame(Renderer& renderer, Font& font, const FrameSpec& spec, const FrameData& frame,
                  const FrameTitles& titles) {
  validate(spec);
  const FrameLayout layout = layout_frame(spec.width, spec.height, spec.view, spec.field);
  Image image = renderer.draw(disc_scene(spec, layout, frame));
  if (!layout.decorated) return image;
  const int fs = layout.font_px;
  AxesStyle axes;
  axes.font_px = fs;
  axes.tick_px = std::max(3, fs / 3);
  axes.line_px = std::max(1, fs / 16);
  draw_axes(image, font, layout.plot, {spec.view.xmin, spec.view.xmax, false, "x"},
            {spec.view.ymin, spec.view.ymax, false, "y"}, axes);
  const PixelRect& band = layout.title;
  const std::string left = titles.left.empty() ? time_label(frame.time) : titles.left;
  font.draw(image, left, fs, band.x, band.bottom(), {0.0, 1.0}, kBlack);
  if (!titles.right.empty()) font.draw(image, titles.right, fs, band.right(), band.bottom(), {1.0, 1.0}, kBlack);
  if (spec.field) draw_colour_bar(image, font, layout.colour_bar, spec, fs);
  return image;
}

}  // namespace sphdrop::render

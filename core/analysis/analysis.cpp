#include "core/analysis/analysis.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace sphdrop::analysis {

namespace {

constexpr double pi = 3.14159265358979323846;

struct Centre {
  double x = 0, y = 0;
};

Centre centre_of_mass(const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<double>* mass) {
  Centre c;
  double m_sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double m = mass ? (*mass)[i] : 1.0;
    c.x += m * x[i];
    c.y += m * y[i];
    m_sum += m;
  }
  c.x /= m_sum;
  c.y /= m_sum;
  return c;
}

std::vector<double> radii(const std::vector<double>& x, const std::vector<double>& y, Centre c) {
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) r[i] = std::hypot(x[i] - c.x, y[i] - c.y);
  return r;
}

// Radius where a decreasing profile first falls below `level` beyond r_start.
double crossing(const std::vector<double>& r, const std::vector<double>& f, double level,
                double r_start) {
  for (std::size_t i = 1; i < r.size(); ++i) {
    if (r[i] < r_start) continue;
    if (f[i - 1] >= level && f[i] < level)
      return r[i - 1] + (level - f[i - 1]) * (r[i] - r[i - 1]) / (f[i] - f[i - 1]);
  }
  return r.empty() ? 0 : r.back();
}

}  // namespace

RadialProfile radial_profile(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& mass, double bin) {
  RadialProfile p;
  if (x.empty() || !(bin > 0)) return p;
  const Centre c = centre_of_mass(x, y, &mass);
  const auto r = radii(x, y, c);
  const double r_max = *std::max_element(r.begin(), r.end());
  const std::size_t bins = static_cast<std::size_t>(r_max / bin) + 3;
  p.r.resize(bins);
  p.density.assign(bins, 0.0);
  for (std::size_t i = 0; i < r.size(); ++i)
    p.density[static_cast<std::size_t>(r[i] / bin)] += mass[i];
  for (std::size_t k = 0; k < bins; ++k) {
    p.r[k] = (k + 0.5) * bin;
    p.density[k] /= pi * bin * bin * (2.0 * k + 1.0);  // ring area pi ((k+1)^2 - k^2) bin^2
  }
  // core value over r < R/2, with R the equivalent radius of a uniform disc
  double r2 = 0, m_sum = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    r2 += mass[i] * r[i] * r[i];
    m_sum += mass[i];
  }
  const double R = std::sqrt(2 * r2 / m_sum);
  double mass_core = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i] < 0.5 * R) mass_core += mass[i];
  p.core_density = mass_core / (pi * 0.25 * R * R);
  p.r90 = crossing(p.r, p.density, 0.9 * p.core_density, 0.5 * R);
  p.r10 = crossing(p.r, p.density, 0.1 * p.core_density, p.r90);
  return p;
}

RingStructure ring_structure(const std::vector<double>& x, const std::vector<double>& y,
                             double bin, double spacing, double contrast) {
  if (x.empty()) return {};
  return ring_structure_of_radii(radii(x, y, centre_of_mass(x, y, nullptr)), bin, spacing,
                                 contrast);
}

RingStructure ring_structure_of_radii(const std::vector<double>& r, double bin, double spacing,
                                      double contrast) {
  RingStructure rs;
  if (r.empty()) return rs;
  const double r_max = *std::max_element(r.begin(), r.end());
  const std::size_t bins = static_cast<std::size_t>(r_max / bin) + 3;
  std::vector<double> hist(bins, 0.0);
  for (double ri : r) hist[static_cast<std::size_t>(ri / bin)] += 1.0;
  // raw counts, not smoothed: rings are only a few bins wide
  std::vector<std::size_t> peaks;  // local maxima, innermost first
  for (std::size_t k = 1; k + 1 < bins; ++k)
    if (hist[k] > 0 && hist[k] >= hist[k - 1] && hist[k] > hist[k + 1]) peaks.push_back(k);
  if (peaks.empty()) return rs;
  // particles in a peak: the histogram between the dips on either side
  auto dip_between = [&](std::size_t lo, std::size_t hi, std::size_t& at) {
    at = lo;
    for (std::size_t j = lo; j <= hi; ++j)
      if (hist[j] < hist[at]) at = j;
    return hist[at];
  };
  std::vector<std::size_t> rings;
  std::size_t outer_edge = bins - 1;
  for (std::size_t i = peaks.size(); i-- > 0;) {
    const std::size_t k = peaks[i];
    std::size_t inner_at = 0;  // the innermost peak counts down to r = 0
    const double inner_dip = i > 0 ? dip_between(peaks[i - 1], k, inner_at) : 0.0;
    double count = 0;
    for (std::size_t j = inner_at; j <= outer_edge; ++j) count += hist[j];
    const double full_ring = 0.5 * 2.0 * 3.14159265358979323846 * ((k + 0.5) * bin) / spacing;
    if (count < full_ring || (i > 0 && inner_dip >= contrast * hist[k])) {
      if (count >= full_ring && rings.empty()) rings.push_back(k);  // an unseparated outer ring
      break;
    }
    rings.push_back(k);
    outer_edge = inner_at;
  }
  rs.rings = static_cast<int>(rings.size());
  for (auto it = rings.rbegin(); it != rings.rend(); ++it) rs.radii.push_back((*it + 0.5) * bin);
  if (!rs.radii.empty()) {
    rs.outer_radius = rs.radii.back();
    rs.thickness = rs.radii.back() - rs.radii.front() + spacing;
  }
  return rs;
}

SurfaceLayers surface_layers(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& rho, double bin, double threshold) {
  SurfaceLayers out;
  const std::size_t n = std::min({x.size(), y.size(), rho.size()});
  if (n == 0) return out;
  const auto r = radii(x, y, centre_of_mass(x, y, nullptr));
  double r2 = 0;
  for (std::size_t i = 0; i < n; ++i) r2 += r[i] * r[i];
  const double R = std::sqrt(2 * r2 / n);
  double rho_core = 0;
  std::size_t n_core = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (r[i] < 0.5 * R) rho_core += rho[i], ++n_core;
  if (n_core == 0) return out;
  out.bulk_density = rho_core / n_core;
  const double spacing = 1.0 / std::sqrt(n_core / (pi * 0.25 * R * R));
  std::vector<double> deficit;
  for (std::size_t i = 0; i < n; ++i)
    if (rho[i] < threshold * out.bulk_density) deficit.push_back(r[i]);
  out.deficit_particles = deficit.size();
  if (deficit.empty()) return out;
  out.r_inner = *std::min_element(deficit.begin(), deficit.end());
  out.r_outer = *std::max_element(deficit.begin(), deficit.end());
  out.r_mean = std::accumulate(deficit.begin(), deficit.end(), 0.0) / deficit.size();
  out.equivalent_layers = deficit.size() * spacing / (2 * pi * out.r_mean);
  // no contrast test: the deficit particles have no bulk inside them to be separated from
  out.layers = ring_structure_of_radii(deficit, bin, spacing, 1e300).rings;
  return out;
}

FieldTexture field_texture(const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<double>& f, const std::vector<unsigned char>& use,
                           double radius) {
  FieldTexture t;
  const std::size_t n = std::min({x.size(), y.size(), f.size(), use.size()});
  std::vector<std::size_t> sel;
  for (std::size_t i = 0; i < n; ++i)
    if (use[i]) sel.push_back(i);
  t.particles = sel.size();
  if (sel.size() < 3) return t;
  t.min = t.max = f[sel[0]];
  for (std::size_t i : sel) t.mean += f[i], t.min = std::min(t.min, f[i]), t.max = std::max(t.max, f[i]);
  t.mean /= sel.size();
  std::vector<double> d, shell, smooth;
  const double r2 = radius * radius;
  for (std::size_t i : sel) {
    double sum = 0;
    int count = 0;
    for (std::size_t j : sel)
      if (j != i && (x[i] - x[j]) * (x[i] - x[j]) + (y[i] - y[j]) * (y[i] - y[j]) < r2)
        sum += f[j] - t.mean, ++count;
    if (count == 0) continue;
    d.push_back(f[i] - t.mean);
    shell.push_back(sum / count);
    smooth.push_back(0.5 * (f[i] - t.mean + sum / count));
  }
  auto sd_of = [](const std::vector<double>& v) {
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double s2 = 0;
    for (double e : v) s2 += (e - m) * (e - m);
    return std::sqrt(s2 / v.size());
  };
  if (d.size() < 3) return t;
  t.sd = sd_of(d);
  t.smoothed_sd = sd_of(smooth);
  const double md = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
  const double ms = std::accumulate(shell.begin(), shell.end(), 0.0) / shell.size();
  double cov = 0, vd = 0, vs = 0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    cov += (d[k] - md) * (shell[k] - ms);
    vd += (d[k] - md) * (d[k] - md);
    vs += (shell[k] - ms) * (shell[k] - ms);
  }
  t.neighbour_correlation = vd > 0 && vs > 0 ? cov / std::sqrt(vd * vs) : 0;
  return t;
}

ExtentShape extent_shape(const std::vector<double>& x, const std::vector<double>& y) {
  ExtentShape e;
  if (x.size() < 2) return e;
  const Shape s = shape(x, y, std::vector<double>(x.size(), 1.0));
  e.angle = 0.5 * std::atan2(2 * s.ixy, s.ixx - s.iyy);  // major axis of the inertia ellipse
  const double c = std::cos(e.angle), sn = std::sin(e.angle);
  double u_lo = 1e308, u_hi = -1e308, v_lo = 1e308, v_hi = -1e308;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - s.cx, dy = y[i] - s.cy;
    const double u = c * dx + sn * dy, v = -sn * dx + c * dy;
    u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
  }
  e.semi_major = 0.5 * (u_hi - u_lo);
  e.semi_minor = 0.5 * (v_hi - v_lo);
  if (e.semi_minor > e.semi_major) {  // a near-circle: the inertia axes are arbitrary
    std::swap(e.semi_major, e.semi_minor);
    e.angle += 0.5 * pi;
  }
  e.aspect_ratio = e.semi_minor > 0 ? e.semi_major / e.semi_minor : 0;
  return e;
}

Pairing pairing(const std::vector<double>& x, const std::vector<double>& y,
                const std::vector<unsigned char>& use, double spacing, double threshold) {
  Pairing out;
  const std::size_t n = x.size();
  if (n < 2) return out;
  // uniform grid with about one particle per cell; search rings until the nearest is certain
  double xmin = x[0], xmax = x[0], ymin = y[0], ymax = y[0];
  for (std::size_t i = 0; i < n; ++i) {
    xmin = std::min(xmin, x[i]), xmax = std::max(xmax, x[i]);
    ymin = std::min(ymin, y[i]), ymax = std::max(ymax, y[i]);
  }
  const double cell = std::max(std::sqrt((xmax - xmin) * (ymax - ymin) / n), 1e-12);
  const long nx = static_cast<long>((xmax - xmin) / cell) + 1, ny = static_cast<long>((ymax - ymin) / cell) + 1;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(nx * ny));
  auto cx = [&](double v) { return std::min(nx - 1, static_cast<long>((v - xmin) / cell)); };
  auto cy = [&](double v) { return std::min(ny - 1, static_cast<long>((v - ymin) / cell)); };
  for (std::size_t i = 0; i < n; ++i) grid[cy(y[i]) * nx + cx(x[i])].push_back(i);
  std::vector<double> nearest;
  for (std::size_t i = 0; i < n; ++i) {
    if (!use[i]) continue;
    double best = 1e308;
    const long ix = cx(x[i]), iy = cy(y[i]);
    for (long ring = 0; ring <= std::max(nx, ny); ++ring) {
      if (best < (ring - 1) * cell) break;  // nothing in this ring can be closer
      for (long jy = iy - ring; jy <= iy + ring; ++jy)
        for (long jx = ix - ring; jx <= ix + ring; ++jx) {
          if (std::max(std::labs(jx - ix), std::labs(jy - iy)) != ring) continue;
          if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
          for (std::size_t j : grid[jy * nx + jx])
            if (j != i) best = std::min(best, std::hypot(x[i] - x[j], y[i] - y[j]));
        }
    }
    nearest.push_back(best);
  }
  out.particles = nearest.size();
  if (nearest.empty()) return out;
  std::vector<double> sorted = nearest;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  out.median_nearest = sorted[sorted.size() / 2];
  std::size_t paired = 0;
  for (double d : nearest) paired += d < threshold * spacing;
  out.paired_fraction = static_cast<double>(paired) / nearest.size();
  return out;
}

namespace {

struct EllipticFrame {
  double cx, cy, A, B;
};

EllipticFrame elliptic_frame(const std::vector<double>& x, const std::vector<double>& y) {
  const std::vector<double> ones(x.size(), 1.0);
  const Shape s = shape(x, y, ones);
  const double n = static_cast<double>(x.size());
  // a uniform ellipse of semi-axes A, B has I_xx / N = A^2 / 4
  return {s.cx, s.cy, 2.0 * std::sqrt(s.ixx / n), 2.0 * std::sqrt(s.iyy / n)};
}

}  // namespace

TangentialMigration tangential_migration(const std::vector<double>& x0,
                                         const std::vector<double>& y0,
                                         const std::vector<double>& x1,
                                         const std::vector<double>& y1,
                                         double boundary_fraction) {
  TangentialMigration out;
  const std::size_t n = std::min(x0.size(), x1.size());
  if (n < 10) return out;
  const EllipticFrame f0 = elliptic_frame(x0, y0), f1 = elliptic_frame(x1, y1);
  std::vector<double> radius(n);
  for (std::size_t i = 0; i < n; ++i)
    radius[i] = std::hypot((x0[i] - f0.cx) / f0.A, (y0[i] - f0.cy) / f0.B);
  std::vector<double> sorted = radius;
  const std::size_t cut = static_cast<std::size_t>((1.0 - boundary_fraction) * (n - 1));
  std::nth_element(sorted.begin(), sorted.begin() + cut, sorted.end());
  const double threshold = sorted[cut];
  double before = 0, after = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (radius[i] < threshold) continue;
    before += std::fabs(std::sin(std::atan2((y0[i] - f0.cy) / f0.B, (x0[i] - f0.cx) / f0.A)));
    after += std::fabs(std::sin(std::atan2((y1[i] - f1.cy) / f1.B, (x1[i] - f1.cx) / f1.A)));
    ++out.particles;
  }
  out.mean_abs_sin_before = before / out.particles;
  out.mean_abs_sin_after = after / out.particles;
  out.shift = out.mean_abs_sin_after - out.mean_abs_sin_before;
  return out;
}

Shape shape(const std::vector<double>& x, const std::vector<double>& y,
            const std::vector<double>& mass) {
  Shape s;
  const Centre c = centre_of_mass(x, y, &mass);
  s.cx = c.x;
  s.cy = c.y;
  double m_sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - c.x, dy = y[i] - c.y;
    s.ixx += mass[i] * dx * dx;
    s.iyy += mass[i] * dy * dy;
    s.ixy += mass[i] * dx * dy;
    m_sum += mass[i];
  }
  const double tr = s.ixx + s.iyy;
  const double disc = std::sqrt((s.ixx - s.iyy) * (s.ixx - s.iyy) + 4 * s.ixy * s.ixy);
  const double l_max = 0.5 * (tr + disc), l_min = 0.5 * (tr - disc);
  s.aspect_ratio = l_min > 0 ? std::sqrt(l_max / l_min) : 0;
  s.deformation = (s.iyy - s.ixx) / tr;
  s.radius = std::sqrt(2 * tr / m_sum);
  return s;
}

namespace {

/// The turning points of D (indices of its local maxima and minima, alternating): a maximum
/// counts once D has fallen below it by more than the hysteresis, 2 % of max |D| (a minimum
/// likewise), so that noise below that makes none. Zero crossings play no part: a drop that
/// oscillates about a deformed shape (a yield stress, docs/validation.md study 6) has its
/// extrema too. The first and last samples are never turning points.
std::vector<std::size_t> turning_points(const std::vector<double>& D, std::size_t n) {
  std::vector<std::size_t> turns;
  double scale = 0;
  for (std::size_t i = 0; i < n; ++i) scale = std::max(scale, std::fabs(D[i]));
  const double hysteresis = 0.02 * scale;
  if (n < 3 || !(hysteresis > 0)) return turns;
  int heading = 0;  // +1 rising towards a maximum, -1 falling towards a minimum, 0 not yet known
  std::size_t hi = 0, lo = 0;  // the highest and lowest sample since the last turning point
  auto turn = [&](std::size_t at) {
    if (at > 0 && at + 1 < n) turns.push_back(at);
  };
  for (std::size_t i = 1; i < n; ++i) {
    if (D[i] > D[hi]) hi = i;
    if (D[i] < D[lo]) lo = i;
    if (heading >= 0 && D[i] < D[hi] - hysteresis) {  // the maximum at hi is behind us
      if (heading > 0) turn(hi);
      heading = -1;
      lo = i;
    } else if (heading <= 0 && D[i] > D[lo] + hysteresis) {  // the minimum at lo is behind us
      if (heading < 0) turn(lo);
      heading = 1;
      hi = i;
    }
  }
  return turns;
}

}  // namespace

Oscillation oscillation(const std::vector<double>& t, const std::vector<double>& D) {
  Oscillation o;
  const std::size_t n = std::min(t.size(), D.size());
  for (std::size_t i = 1; i < n; ++i)
    if ((D[i - 1] > 0) != (D[i] > 0) && D[i - 1] != D[i])
      o.zero_crossings.push_back(t[i - 1] - D[i - 1] * (t[i] - t[i - 1]) / (D[i] - D[i - 1]));
  for (const std::size_t best : turning_points(D, n)) {
    // parabola through the three samples around the turning point
    const double t0 = t[best - 1], t1 = t[best], t2 = t[best + 1];
    const double d0 = D[best - 1], d1 = D[best], d2 = D[best + 1];
    const double denom = (t0 - t1) * (t0 - t2) * (t1 - t2);
    const double A = (t2 * (d1 - d0) + t1 * (d0 - d2) + t0 * (d2 - d1)) / denom;
    const double B = (t2 * t2 * (d0 - d1) + t1 * t1 * (d2 - d0) + t0 * t0 * (d1 - d2)) / denom;
    const double C = d1 - A * t1 * t1 - B * t1;
    double te = t1, de = d1;
    if (A != 0) {
      te = -B / (2 * A);
      if (te < t0 || te > t2) te = t1;
      de = A * te * te + B * te + C;
    }
    o.extrema.push_back({te, de});
  }
  for (std::size_t k = 2; k < o.zero_crossings.size(); ++k)
    o.period_estimates.push_back(o.zero_crossings[k] - o.zero_crossings[k - 2]);
  if (!o.period_estimates.empty())
    o.period = std::accumulate(o.period_estimates.begin(), o.period_estimates.end(), 0.0) /
               o.period_estimates.size();
  if (o.extrema.size() >= 2) {  // least-squares slope of log|D| against t
    double st = 0, sl = 0, stt = 0, stl = 0;
    for (const auto& e : o.extrema) {
      const double l = std::log(std::fabs(e[1]));
      st += e[0];
      sl += l;
      stt += e[0] * e[0];
      stl += e[0] * l;
    }
    const double m = static_cast<double>(o.extrema.size());
    o.decay_rate = -(m * stl - st * sl) / (m * stt - st * st);
  }
  return o;
}

Dissipation dissipation(const std::vector<double>& t, const std::vector<double>& ke,
                        double fraction) {
  Dissipation d;
  const std::size_t n = std::min(t.size(), ke.size());
  std::size_t peak = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (ke[i] > ke[peak]) peak = i;
  if (n == 0) return d;
  d.ke_max = ke[peak];
  d.t_ke_max = t[peak];
  const double level = fraction * d.ke_max;
  for (std::size_t i = peak + 1; i < n; ++i)
    if (ke[i] <= level) {
      d.t_dissipated = t[i - 1] + (level - ke[i - 1]) * (t[i] - t[i - 1]) / (ke[i] - ke[i - 1]);
      break;
    }
  return d;
}

}  // namespace sphdrop::analysis

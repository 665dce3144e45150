#include "ntrfc/board/telemetry.hpp"

#include <chrono>
#include <cstdio>

namespace ntrfc::board {

namespace {

/// A JSON number (NaN and infinities as null: JSON has neither).
void number(std::string& o, double v) {
  if (!std::isfinite(v)) {
    o += "null";
    return;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  o += b;
}

void key(std::string& o, const char* k) {
  o += '"';
  o += k;
  o += "\":";
}

/// A JSON string of the project's own names (no quote or control character in them).
void text(std::string& o, const char* k, const char* v) {
  key(o, k);
  o += '"';
  o += v;
  o += "\",";
}

constexpr const char* kAxes[6] = {"x", "y", "z", "rx", "ry", "rz"};

void axes(std::string& o, const char* k, const double* v, int n) {
  key(o, k);
  o += '{';
  for (int a = 0; a < n; ++a) {
    if (a) o += ',';
    key(o, kAxes[a]);
    number(o, v[a]);
  }
  o += "},";
}

}  // namespace

std::string telemetry_json(const TelemetrySample& s, const TelemetryContext& c, std::uint64_t dropped) {
  std::string o;
  o.reserve(768);
  o += '{';
  key(o, "t");
  number(o, s.t_s);
  o += ',';
  key(o, "tick");
  o += std::to_string(s.tick) + ',';
  text(o, "phase", hal::to_string(s.phase));
  key(o, "phase_code");
  o += std::to_string(static_cast<int>(s.phase)) + ',';
  text(o, "supervisor", to_string(s.supervisor));
  key(o, "supervisor_code");
  o += std::to_string(static_cast<int>(s.supervisor)) + ',';
  text(o, "reason", to_string(s.reason));
  key(o, "reason_code");
  o += std::to_string(static_cast<int>(s.reason)) + ',';
  std::array<double, TelemetrySample::kMaxCart> F_ref{};
  for (int a = 0; a < s.cart; ++a) {
    const double k = c.k_F[static_cast<std::size_t>(a)];
    F_ref[static_cast<std::size_t>(a)] = k != 0 ? s.xdot_C[static_cast<std::size_t>(a)] / k : 0.0;
  }
  axes(o, "F_M", s.F_M.data(), s.cart);
  axes(o, "F_ref", F_ref.data(), s.cart);
  axes(o, "xdot_C", s.xdot_C.data(), s.cart);
  key(o, "theta");
  o += '{';
  for (int j = 0; j < s.joints; ++j) {
    if (j) o += ',';
    o += '"' + std::to_string(j) + "\":";
    number(o, s.theta[static_cast<std::size_t>(j)]);
  }
  o += "},";
  key(o, "sigma_min");
  number(o, s.sigma_min);
  o += ',';
  key(o, "overruns");
  o += std::to_string(s.overruns) + ',';
  key(o, "stepped");
  o += s.stepped ? "1," : "0,";
  key(o, "bus_load");
  o += '{';
  for (std::size_t b = 0; b < c.bus_loads.size(); ++b) {
    if (b) o += ',';
    key(o, c.bus_loads[b].first.c_str());
    number(o, c.bus_loads[b].second);
  }
  o += "},";
  key(o, "dropped");
  o += std::to_string(dropped) + '}';
  return o;
}

std::string TelemetrySender::open(const std::string& address, std::uint16_t port, TelemetryContext context) {
  context_ = std::move(context);
  const std::string err = link_.open("0.0.0.0", 0, address, port);
  return err;
}

std::string start_telemetry(TelemetrySender& sender, const config::BoardConfig& cfg) {
  if (!cfg.telemetry_on()) return "";
  TelemetryContext c;
  for (std::size_t a = 0; a < c.k_F.size() && a < cfg.k_F.size(); ++a) c.k_F[a] = cfg.k_F[a];
  for (const config::BusLoad& l : config::bus_loads(cfg)) c.bus_loads.emplace_back(l.name, l.load);
  const std::string err = sender.open(cfg.telemetry_address, static_cast<std::uint16_t>(cfg.telemetry_port), std::move(c));
  if (!err.empty()) return cfg.source + ": telemetry.address: " + err;
  sender.start();
  return "";
}

void TelemetrySender::drain() {
  TelemetrySample s;
  while (ring_.pop(s)) {
    const std::string j = telemetry_json(s, context_, ring_.dropped());
    if (link_.send(reinterpret_cast<const std::uint8_t*>(j.data()), j.size()))
      sent_.fetch_add(1);
    else
      failures_.fetch_add(1);  // no receiver yet (ECONNREFUSED) or a full socket: the record is gone
  }
}

void TelemetrySender::start() {
  if (!link_.is_open() || thread_.joinable()) return;
  running_ = true;
  thread_ = std::thread([this] {
    while (running_.load()) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    drain();
  });
}

void TelemetrySender::stop() {
  if (thread_.joinable()) {
    running_ = false;
    thread_.join();
  }
  if (link_.is_open()) drain();
}

}  // namespace ntrfc::board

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

void integer(std::string& o, const char* k, unsigned long long v) {
  key(o, k);
  o += std::to_string(v) + ',';
}

/// An object of n numbers: name(i) -> value(i).
template <class Name, class Value>
void object(std::string& o, const char* k, std::size_t n, Name name, Value value) {
  key(o, k);
  o += '{';
  for (std::size_t i = 0; i < n; ++i) {
    if (i) o += ',';
    key(o, name(i));
    number(o, value(i));
  }
  o += "},";
}

constexpr const char* kAxes[6] = {"x", "y", "z", "rx", "ry", "rz"};
constexpr const char* kJoints[7] = {"0", "1", "2", "3", "4", "5", "6"};

}  // namespace

std::string telemetry_json(const TelemetrySample& s, const TelemetryContext& c, std::uint64_t dropped) {
  std::string o;
  o.reserve(768);
  o += '{';
  key(o, "t");
  number(o, s.t_s);
  o += ',';
  integer(o, "tick", s.tick);
  text(o, "phase", hal::to_string(s.phase));
  integer(o, "phase_code", static_cast<unsigned>(s.phase));
  text(o, "supervisor", to_string(s.supervisor));
  integer(o, "supervisor_code", static_cast<unsigned>(s.supervisor));
  text(o, "reason", to_string(s.reason));
  integer(o, "reason_code", static_cast<unsigned>(s.reason));
  const auto axis = [](std::size_t i) { return kAxes[i]; };
  object(o, "F_M", s.cart, axis, [&](std::size_t i) { return s.F_M[i]; });
  object(o, "F_ref", s.cart, axis, [&](std::size_t i) { return c.k_F[i] != 0 ? s.xdot_C[i] / c.k_F[i] : 0.0; });
  object(o, "xdot_C", s.cart, axis, [&](std::size_t i) { return s.xdot_C[i]; });
  object(o, "theta", s.joints, [](std::size_t i) { return kJoints[i]; }, [&](std::size_t i) { return s.theta[i]; });
  key(o, "sigma_min");
  number(o, s.sigma_min);
  o += ',';
  integer(o, "overruns", s.overruns);
  integer(o, "stepped", s.stepped ? 1 : 0);
  object(o, "bus_load", c.bus_loads.size(), [&](std::size_t i) { return c.bus_loads[i].first.c_str(); },
         [&](std::size_t i) { return c.bus_loads[i].second; });
  key(o, "dropped");
  o += std::to_string(dropped) + '}';
  return o;
}

std::string TelemetrySender::open(const std::string& address, std::uint16_t port, TelemetryContext context) {
  context_ = std::move(context);
  return link_.open("0.0.0.0", 0, address, port);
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

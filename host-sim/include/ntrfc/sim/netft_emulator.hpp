// An ATI Net F/T (or Axia) streaming RDT records over a datagram link, for host-sim and tests:
// it takes the RDT requests (start streaming, stop, set software bias), and while streaming each
// send() is one record of the wrench the plant set, in counts (counts per force and per torque),
// minus the software bias, plus optional count noise, with the next rdt_sequence. Fault injection: records dropped (a gap),
// a record sent twice or an old one again (out of order), a status word, silence.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Dense>

#include "ntrfc/hal/ati/netft_rdt.hpp"
#include "ntrfc/hal/net/datagram.hpp"
#include "ntrfc/sim/count_noise.hpp"

namespace ntrfc::sim {

class NetFtEmulator {
 public:
  NetFtEmulator(hal::DatagramLink& link, double counts_per_force, double counts_per_torque)
      : link_(link), cpf_(counts_per_force), cpt_(counts_per_torque) {}

  void set_wrench(const Eigen::Matrix<double, 6, 1>& w) { wrench_ = w; }
  /// Count noise: each record adds an independent integer in [-counts, counts] to each axis (a
  /// real sensor's counts always move; the frozen-sensor watchdog relies on it). Seeded.
  void set_noise(int counts, std::uint32_t seed) { noise_.set(counts, seed); }

  /// Handle the requests that arrived (at most 16 a call).
  void poll() {
    std::uint8_t buf[hal::netft::kRequestBytes + 1];
    for (int guard = 0; guard < 16; ++guard) {
      const long n = link_.receive(buf, sizeof buf);
      if (n < 0) break;
      hal::netft::Request r;
      if (!hal::netft::decode(buf, static_cast<std::size_t>(n), r)) {
        ++bad_requests_;
        continue;
      }
      ++requests_;
      if (r.command == hal::netft::Command::kStartStreaming) {
        streaming_ = true;
        remaining_ = r.sample_count;
      } else if (r.command == hal::netft::Command::kStop) {
        streaming_ = false;
      } else {
        bias_ = counts_now();  // set software bias: the wrench now reads zero
      }
    }
  }

  /// One record of the wrench now, if streaming (the sensor's own rate: once a call).
  void send() {
    if (!streaming_) return;
    hal::netft::Record r;
    r.rdt_sequence = ++rdt_seq_;
    r.ft_sequence = ++ft_seq_;
    r.status = status_;
    const Eigen::Matrix<double, 6, 1> c = counts_now() - bias_;
    for (int i = 0; i < 6; ++i) r.counts[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(c(i)) + noise_.next();
    if (remaining_ > 0 && --remaining_ == 0) streaming_ = false;
    if (drop_ > 0) {  // lost on the way
      --drop_;
      return;
    }
    put(r);
    if (repeat_old_ && have_old_) put(old_);  // an old record again: out of order
    if (repeat_old_) repeat_old_ = false;
    old_ = r;
    have_old_ = true;
    ++sent_;
  }

  // Fault injection.
  void drop_next(int n) { drop_ = n; }
  void repeat_previous_once() { repeat_old_ = true; }
  void set_status(std::uint32_t s) { status_ = s; }
  void set_silent(bool s) { silent_ = s; }

  bool streaming() const { return streaming_; }
  std::uint32_t requests() const { return requests_; }
  std::uint32_t bad_requests() const { return bad_requests_; }
  std::uint64_t sent() const { return sent_; }

 private:
  Eigen::Matrix<double, 6, 1> counts_now() const {
    Eigen::Matrix<double, 6, 1> c;
    for (int i = 0; i < 6; ++i) c(i) = std::round(wrench_(i) * (i < 3 ? cpf_ : cpt_));
    return c;
  }
  void put(const hal::netft::Record& r) {
    if (silent_) return;
    const auto b = hal::netft::encode(r);
    link_.send(b.data(), b.size());
  }

  hal::DatagramLink& link_;
  double cpf_, cpt_;
  Eigen::Matrix<double, 6, 1> wrench_ = Eigen::Matrix<double, 6, 1>::Zero(), bias_ = Eigen::Matrix<double, 6, 1>::Zero();
  bool streaming_ = false, silent_ = false, repeat_old_ = false, have_old_ = false;
  std::uint32_t remaining_ = 0, rdt_seq_ = 0, ft_seq_ = 0, status_ = 0, requests_ = 0, bad_requests_ = 0;
  int drop_ = 0;
  CountNoise noise_;
  std::uint64_t sent_ = 0;
  hal::netft::Record old_{};
};

}  // namespace ntrfc::sim

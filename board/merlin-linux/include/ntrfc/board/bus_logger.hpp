// The board's bus log, written off the real-time loop: a non-real-time thread drains the frame
// ring the board's LoggingCanBus decorators fill (hal/can/logging_bus.hpp) into a pcap capture
// and/or a candump log. The loop only pushes into the ring; the files are opened, written and
// closed here.
#pragma once

#include <atomic>
#include <cstdint>
#include <fstream>
#include <string>
#include <thread>

#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/can/logging_bus.hpp"

namespace ntrfc::board {

class BusLogger {
 public:
  explicit BusLogger(hal::FrameLog& log) : log_(log) {}
  ~BusLogger() { stop(); }
  BusLogger(const BusLogger&) = delete;
  BusLogger& operator=(const BusLogger&) = delete;

  /// Opens the outputs (either may be ""); "" or one line naming the file and the reason.
  std::string open(const std::string& pcap_path, const std::string& candump_path, const std::string& iface);
  /// Starts the writer thread.
  void start();
  /// Drains what is left, closes the files, joins the thread.
  void stop();
  std::uint64_t written() const { return written_.load(); }

 private:
  void drain();

  hal::FrameLog& log_;
  hal::PcapWriter pcap_;
  std::ofstream candump_;
  std::string iface_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> written_{0};
};

}  // namespace ntrfc::board

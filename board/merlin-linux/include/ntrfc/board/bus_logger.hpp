// The board's bus log, written off the real-time loop: a non-real-time thread drains the frame
// ring the board's LoggingCanBus decorators fill (hal/can/logging_bus.hpp) into a pcap capture
// and/or a candump log. The loop only pushes into the ring; the files are opened, written and
// closed here. The candump log holds every bus (each line names its interface); the pcap capture
// is one file per bus (a capture has one link), named by pcap_path_for().
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "ntrfc/hal/can/log.hpp"
#include "ntrfc/hal/can/logging_bus.hpp"

namespace ntrfc::board {

class BusLogger {
 public:
  explicit BusLogger(hal::FrameLog& log) : log_(log) {}
  ~BusLogger() { stop(); }
  BusLogger(const BusLogger&) = delete;
  BusLogger& operator=(const BusLogger&) = delete;

  static constexpr std::size_t kMaxBuses = 8;
  /// Opens the outputs (either may be ""), for buses on `interfaces` (bus index -> interface);
  /// "" or one line naming the file and the reason.
  std::string open(const std::string& pcap_path, const std::string& candump_path, const std::vector<std::string>& interfaces,
                   const std::vector<std::string>& bus_names = {});
  /// The pcap file of one bus: `path` itself with one bus, else "{bus}" in it replaced by the bus's
  /// name, or ".NAME" put before the extension.
  static std::string pcap_path_for(const std::string& path, const std::string& bus_name, std::size_t buses);
  /// Starts the writer thread.
  void start();
  /// Drains what is left, closes the files, joins the thread.
  void stop();
  std::uint64_t written() const { return written_.load(); }

 private:
  void drain();

  hal::FrameLog& log_;
  std::array<hal::PcapWriter, kMaxBuses> pcap_;
  std::ofstream candump_;
  std::vector<std::string> ifaces_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> written_{0};
};

}  // namespace ntrfc::board

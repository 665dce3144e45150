#include "ntrfc/board/bus_logger.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>

namespace ntrfc::board {

std::string BusLogger::open(const std::string& pcap_path, const std::string& candump_path, const std::string& iface) {
  iface_ = iface;
  if (!pcap_path.empty()) {
    const std::string err = pcap_.open(pcap_path);
    if (!err.empty()) return "log.pcap: " + err;
  }
  if (!candump_path.empty()) {
    candump_.open(candump_path);
    if (!candump_) return "log.candump: cannot write " + candump_path + ": " + std::strerror(errno);
  }
  return "";
}

void BusLogger::drain() {
  hal::CanFrame f;
  while (log_.pop(f)) {
    if (pcap_.is_open()) pcap_.write(f);
    if (candump_.is_open()) candump_ << hal::format_candump(f, iface_) << '\n';
    written_.fetch_add(1);
  }
}

void BusLogger::start() {
  running_ = true;
  thread_ = std::thread([this] {
    while (running_.load()) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    drain();
  });
}

void BusLogger::stop() {
  if (thread_.joinable()) {
    running_ = false;
    thread_.join();
  }
  drain();
  pcap_.close();
  if (candump_.is_open()) candump_.close();
}

}  // namespace ntrfc::board

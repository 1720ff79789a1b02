#include "machine_link.hpp"

#include <QDateTime>

namespace archi::console {
namespace {
constexpr std::size_t kBatch = 8192;  // the core's whole telemetry ring: nothing is left behind
constexpr qint64 kRetryConnect_ms = 250;
}  // namespace

MachineLink::MachineLink(QString shm_name, QObject* parent)
    : QObject(parent), shm_name_(std::move(shm_name)), batch_(kBatch) {
  connect(&poll_timer_, &QTimer::timeout, this, &MachineLink::poll);
}

MachineLink::~MachineLink() = default;

void MachineLink::start(int interval_ms) {
  poll_timer_.setTimerType(Qt::PreciseTimer);
  poll_timer_.start(interval_ms);
}

std::uint64_t MachineLink::dropped() const {
  return client_ ? client_->telemetry_dropped_total() : 0;
}

void MachineLink::go_down(const QString& why) {
  const bool was_up = client_ != nullptr;
  client_.reset();
  latest_.reset();
  batch_count_ = 0;
  down_reason_ = why;
  if (was_up) emit connectionChanged(false);
}

void MachineLink::poll() {
  const qint64 now = QDateTime::currentMSecsSinceEpoch();
  if (!client_) {
    if (now < next_connect_ms_) return;
    next_connect_ms_ = now + kRetryConnect_ms;
    try {
      client_ = std::make_unique<CoreClient>(CoreClient::connect(shm_name_.toStdString()));
    } catch (const ProtocolError& e) {
      down_reason_ = QString::fromStdString(e.what());
      return;
    }
    down_reason_.clear();
    status_ = client_->status();
    client_->skip_telemetry();  // history from before we came is not ours to plot
    emit connectionChanged(true);
  }
  if (!client_->core_alive()) {
    go_down(QString("core lost: no heartbeat from the core on '%1' (stopped or crashed)")
                .arg(shm_name_));
    return;
  }
  if (client_->holds_channel()) client_->heartbeat();
  status_ = client_->status();
  batch_count_ = 0;
  TelemetryRead r;
  do {
    r = client_->read_telemetry(
        std::span<TelemetrySample>(batch_.data() + batch_count_, batch_.size() - batch_count_));
    batch_count_ += r.count;
  } while (r.count > 0 && batch_count_ < batch_.size());
  if (batch_count_ > 0) {
    latest_ = batch_[batch_count_ - 1];
    emit telemetryArrived();
  }
  emit statusChanged();
}

CommandReply MachineLink::refusal(const QString& why) {
  CommandReply r;
  r.accepted = false;
  copy_text(r.text, why.toStdString());
  return r;
}

template <class Call>
CommandReply MachineLink::guarded(CommandKind kind, Call&& call) {
  CommandReply reply;
  if (!client_) {
    reply = refusal("no core: " + down_reason_);
  } else {
    try {
      reply = call(*client_);
    } catch (const ProtocolError& e) {
      reply = refusal(QString::fromStdString(e.what()));
    }
  }
  emit commandAnswered(kind, reply);
  return reply;
}

CommandReply MachineLink::send(const Command& command) {
  return guarded(command.kind, [&](CoreClient& c) { return c.send(command); });
}

CommandReply MachineLink::send_program(std::span<const Segment> segments) {
  return guarded(CommandKind::program_commit,
                 [&](CoreClient& c) { return c.send_program(segments); });
}

CommandReply MachineLink::estop() {
  return guarded(CommandKind::estop, [](CoreClient& c) { return c.estop(); });
}

}  // namespace archi::console

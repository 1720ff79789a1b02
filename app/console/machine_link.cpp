#include "machine_link.hpp"

#include <QDateTime>
#include <chrono>

#include "held_segments.hpp"

namespace archi::console {
namespace {
constexpr std::size_t kBatch = 8192;  // the core's whole telemetry ring: nothing is left behind
constexpr qint64 kRetryConnect_ms = 250;
/// The command thread's heartbeat period while idle (the core wants one every 100 ms).
constexpr std::chrono::milliseconds kHeartbeat{20};
/// The GUI counts as frozen when it has not polled for this long: the heartbeat stops and
/// the core's watchdog (kConsoleTimeout) stops a motion nobody can watch.
constexpr std::int64_t kGuiFrozen_ns = 150'000'000;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

MachineLink::MachineLink(QString shm_name, QObject* parent)
    : QObject(parent), shm_name_(std::move(shm_name)), batch_(kBatch) {
  connect(&poll_timer_, &QTimer::timeout, this, &MachineLink::poll);
  gui_alive_ns_ = now_ns();
  thread_ = std::thread([this] { command_loop(); });
}

MachineLink::~MachineLink() {
  {
    const std::lock_guard lock(mutex_);
    quit_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  thread_.join();
}

void MachineLink::start(int interval_ms) {
  poll_timer_.setTimerType(Qt::PreciseTimer);
  poll_timer_.start(interval_ms);
}

std::uint64_t MachineLink::dropped() const {
  return reader_ ? reader_->telemetry_dropped_total() : 0;
}

void MachineLink::go_down(const QString& why) {
  const bool was_up = reader_ != nullptr;
  reader_.reset();
  latest_.reset();
  batch_count_ = 0;
  down_reason_ = why;
  if (was_up) emit connectionChanged(false);
}

void MachineLink::poll() {
  gui_alive_ns_.store(now_ns(), std::memory_order_release);
  const qint64 now = QDateTime::currentMSecsSinceEpoch();
  if (!reader_) {
    if (now < next_connect_ms_) return;
    next_connect_ms_ = now + kRetryConnect_ms;
    try {
      reader_ = std::make_unique<CoreClient>(CoreClient::connect(shm_name_.toStdString()));
    } catch (const ProtocolError& e) {
      down_reason_ = QString::fromStdString(e.what());
      return;
    }
    down_reason_.clear();
    status_ = reader_->status();
    reader_->skip_telemetry();  // history from before we came is not ours to plot
    emit connectionChanged(true);
  }
  const bool alive = reader_->core_alive();
  if (alive) {
    try {
      status_ = reader_->status();
    } catch (const ProtocolError& e) {
      go_down(QString::fromStdString(e.what()));
      return;
    }
  }
  // Also when the core is gone: what it published before is still mapped, and a recorder
  // keeps it.
  read_batch();
  if (!alive) {
    go_down(QString("core lost: no heartbeat from the core on '%1' (stopped or crashed)")
                .arg(shm_name_));
    return;
  }
  emit statusChanged();
}

void MachineLink::read_batch() {
  batch_count_ = 0;
  TelemetryRead r;
  do {
    r = reader_->read_telemetry(
        std::span<TelemetrySample>(batch_.data() + batch_count_, batch_.size() - batch_count_));
    batch_count_ += r.count;
  } while (r.count > 0 && batch_count_ < batch_.size());
  if (batch_count_ > 0) {
    latest_ = batch_[batch_count_ - 1];
    emit telemetryArrived();
  }
}

CommandReply MachineLink::refusal(const QString& why) {
  CommandReply r;
  r.accepted = false;
  copy_text(r.text, why.toStdString());
  return r;
}

void MachineLink::deliver(const Request& r, const CommandReply& reply) {
  QMetaObject::invokeMethod(
      this,
      [this, kind = r.kind, handler = r.on_reply, context = r.context, has_context = r.has_context,
       reply] {
        if (handler && (!has_context || context)) handler(reply);
        emit commandAnswered(kind, reply);
      },
      Qt::QueuedConnection);
}

void MachineLink::enqueue(Request r) {
  if (!reader_ && r.kind != CommandKind::estop) {
    deliver(r, refusal("no core: " + down_reason_));
    return;
  }
  {
    const std::lock_guard lock(mutex_);
    r.estop_generation = estop_generation_.load();
    if (r.kind == CommandKind::jog && !queue_.empty() && queue_.back().kind == CommandKind::jog) {
      queue_.back() = std::move(r);  // the newest velocity is the only one that matters
      return;
    }
    queue_.push_back(std::move(r));
    pending_.fetch_add(1, std::memory_order_acq_rel);
  }
  wake_.notify_one();
}

void MachineLink::send(const Command& command, QObject* context, ReplyHandler on_reply) {
  Request r;
  r.context = context;
  r.has_context = context != nullptr;
  r.kind = command.kind;
  r.command = command;
  r.on_reply = std::move(on_reply);
  enqueue(std::move(r));
}

MachineLink::Request MachineLink::program_load(QObject* context, ReplyHandler on_reply) {
  Request r;
  r.context = context;
  r.has_context = context != nullptr;
  r.kind = CommandKind::program_commit;
  r.on_reply = std::move(on_reply);
  return r;
}

void MachineLink::send_program(std::vector<Segment> segments, QObject* context,
                               ReplyHandler on_reply) {
  Request r = program_load(context, std::move(on_reply));
  if (!segments.empty()) r.source = held_segments(std::move(segments));
  enqueue(std::move(r));
}

void MachineLink::send_program(std::function<std::unique_ptr<SegmentSource>()> source,
                               QObject* context, ReplyHandler on_reply) {
  Request r = program_load(context, std::move(on_reply));
  r.source = std::move(source);
  enqueue(std::move(r));
}

void MachineLink::end_feed() {
  feed_.reset();
  source_.reset();
}

void MachineLink::estop() {
  ++estops_;
  // First the flag the core polls every tick: no channel, no queue, no waiting.
  if (reader_) reader_->request_estop();
  std::deque<Request> dropped;
  {
    const std::lock_guard lock(mutex_);
    estop_generation_.fetch_add(1, std::memory_order_acq_rel);
    dropped.swap(queue_);
    pending_.fetch_sub(static_cast<int>(dropped.size()), std::memory_order_acq_rel);
    Request r;
    r.kind = CommandKind::estop;
    r.command = Command::make(CommandKind::estop);
    r.estop_generation = estop_generation_.load();
    queue_.push_back(std::move(r));
    pending_.fetch_add(1, std::memory_order_acq_rel);
  }
  wake_.notify_one();
  for (const Request& r : dropped) deliver(r, refusal("not sent: E-STOP was pressed first"));
}

CommandReply MachineLink::execute(std::unique_ptr<CoreClient>& client, Request& r) {
  if (r.kind != CommandKind::estop &&
      r.estop_generation != estop_generation_.load(std::memory_order_acquire))
    return refusal("not sent: E-STOP was pressed first");
  if (client && !client->core_alive()) client.reset();  // a new core may run under the name
  if (!client) {
    try {
      client = std::make_unique<CoreClient>(CoreClient::connect(shm_name_.toStdString()));
    } catch (const ProtocolError& e) {
      return refusal(QString("no core: %1").arg(e.what()));
    }
  }
  try {
    if (r.kind == CommandKind::estop) {
      end_feed();
      return client->estop();
    }
    if (r.kind != CommandKind::program_commit || !r.source) return client->send(r.command);
    // The program stays with this thread while it streams; a new one replaces it.
    end_feed();
    source_ = r.source();
    if (!source_) return refusal("the program could not be planned again: load it again");
    feed_ = std::make_unique<ProgramFeed>(*source_);
    feed_generation_ = r.estop_generation;
    const CommandReply loaded = feed_->load(*client);
    if (!loaded.accepted || feed_->complete()) end_feed();
    return loaded;
  } catch (const ProtocolError& e) {
    end_feed();
    if (!client->core_alive()) client.reset();
    return refusal(QString::fromStdString(e.what()));
  }
}

void MachineLink::top_up(CoreClient& client) {
  if (feed_generation_ != estop_generation_.load(std::memory_order_acquire)) {
    end_feed();  // an e-stop: the core stops the program; nothing more is sent
    return;
  }
  try {
    const std::optional<CommandReply> r = feed_->top_up(client, client.status());
    if (r && !r->accepted) {
      end_feed();  // the program holds at the end of what the core checked
      Request failed;
      failed.kind = CommandKind::program_commit;
      deliver(failed, *r);
      return;
    }
    if (feed_->complete()) end_feed();
  } catch (const ProtocolError& e) {
    end_feed();
    Request failed;
    failed.kind = CommandKind::program_commit;
    deliver(failed, refusal(QString("the program's next part was not sent: %1").arg(e.what())));
  }
}

void MachineLink::command_loop() {
  std::unique_ptr<CoreClient> client;  // the console's only commanding client
  std::unique_lock lock(mutex_);
  while (!quit_) {
    if (queue_.empty()) {
      wake_.wait_for(lock, kHeartbeat);
      if (quit_) break;
      if (queue_.empty()) {
        const bool gui_alive =
            now_ns() - gui_alive_ns_.load(std::memory_order_acquire) < kGuiFrozen_ns;
        if (client && client->holds_channel() && gui_alive) {
          client->heartbeat();
          if (feed_) {
            lock.unlock();
            top_up(*client);
            lock.lock();
          }
        }
        continue;
      }
    }
    Request r = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    const CommandReply reply = execute(client, r);
    if (!client) end_feed();
    pending_.fetch_sub(1, std::memory_order_acq_rel);
    deliver(r, reply);
    lock.lock();
  }
  lock.unlock();
  end_feed();
  client.reset();  // releases the channel: a motion still running is stopped by the core
}

}  // namespace archi::console

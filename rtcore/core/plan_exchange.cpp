#include "plan_exchange.hpp"

namespace archi {

void describe_change(const MotionContext& then, const MotionContext& now, MessageText& t) {
  if (now.holder != then.holder)
    t << "another client took the command channel";
  else if (now.strategy != then.strategy || now.preload != then.preload)
    t << "the strategy or preload changed";
  else if (now.kp != then.kp || now.kd != then.kd)
    t << "the gains changed";
  else
    t << "nothing";
}

bool PlanExchange::submit(PlanRequest request, const Asked& asked) {
  // Checked under the strategy the machine will run it with.
  request.control = control_;
  request.control.strategy = asked.strategy;
  request.control.preload = asked.preload;
  const std::uint64_t ticket = planner_.request(request);
  if (ticket == 0) {
    replies_.reply(asked.context.holder, request.sequence, false, RejectReason::wrong_state,
                   "the planner is busy; send it again");
    return false;
  }
  pending_ = true;
  answered_ = false;
  ticket_ = ticket;
  sequence_ = request.sequence;
  kind_ = request.kind;
  asked_ = asked;
  return true;
}

std::optional<PlanResult> PlanExchange::take() {
  const std::optional<PlanResult> r = planner_.result();
  if (!r || r->ticket != ticket_) return std::nullopt;
  pending_ = false;
  if (answered_) return std::nullopt;  // cancelled: answered when the stop came
  return r;
}

bool PlanExchange::cancel(std::string_view why) {
  if (!pending_ || answered_) return false;
  planner_.cancel(ticket_);
  answered_ = true;
  if (kind_ == CommandKind::select_strategy) {
    answer(false, RejectReason::plan_cancelled,
           "strategy change cancelled: a stop or a fault came before the rest of the motion was "
           "checked; strategy unchanged");
  } else {
    answer(false, RejectReason::plan_cancelled, why);
  }
  return true;
}

void PlanExchange::answer(bool accepted, RejectReason reason, std::string_view text) {
  replies_.reply(asked_.context.holder, sequence_, accepted, reason, text);
}

}  // namespace archi

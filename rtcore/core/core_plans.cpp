// What a plan check's verdict does to the core (plan_exchange.hpp): a move starts, a program
// batch is taken or dropped, a strategy change during a motion is made or refused, each only
// in the context it was checked in; and what a check is asked in, and how a stop cancels one.
// The command that asked is answered here, once.
#include "command_check.hpp"
#include "core.hpp"

namespace archi {

MotionContext Core::context() const {
  MotionContext m;
  m.strategy = controller_.strategy();
  m.preload = controller_.preload();
  m.kp = controller_.settings().kp;
  m.kd = controller_.settings().kd;
  m.holder = client_watch_.holder();
  return m;
}

PlanExchange::Asked Core::asked_now() const {
  PlanExchange::Asked a;
  a.context = context();
  a.strategy = a.context.strategy;
  a.preload = a.context.preload;
  a.from = hold_;
  return a;
}

void Core::cancel_plan(std::string_view why) {
  if (plans_.cancel(why) && plans_.kind() == CommandKind::program_commit) program_.drop_batch();
}

void Core::take_plan_results() {
  const std::optional<PlanResult> r = plans_.take();
  if (!r) return;
  if (r->kind == CommandKind::select_strategy) {
    finish_strategy_change(*r);
    return;
  }
  const PlanExchange::Asked& asked = plans_.asked();
  Text t;
  const bool same_context = context() == asked.context;
  if (r->kind == CommandKind::program_commit) {
    const bool batch = !program_.loading();
    if (r->ok && same_context) {
      program_.check_passed(r->feed_limit, r->open_end, asked.context);
      if (batch) extend_program(r->feed_limit, r->open_end);
      publisher_.status_changed();
      plans_.answer(true, RejectReason::none, text_of(r->text));
      return;
    }
    if (r->ok) {
      describe_change(asked.context, context(), t);
      t << " while the program was being checked: load it again";
    }
    // The batch is dropped: a first part leaves no program, a later batch what was checked
    // before it, which runs on and holds at its end.
    program_.drop_batch();
    if (batch) {
      if (!r->ok) t << text_of(r->text);
      plans_.answer(false, r->ok ? RejectReason::wrong_state : r->reason, t.view());
      return;
    }
    plans_.answer(false, r->ok ? RejectReason::wrong_state : r->reason,
                  r->ok ? t.view() : text_of(r->text));
    return;
  }
  if (!r->ok) {
    if (homing_.step() == Homing::to_safe_pose) {
      Text h;
      h << "homed; the move to the safe pose was refused: " << text_of(r->text);
      end_homing(h.view());
    }
    plans_.answer(false, r->reason, text_of(r->text));
    return;
  }
  if (!same_context) {
    if (homing_.step() == Homing::to_safe_pose)
      end_homing("homed; the context changed before the move to the safe pose");
    describe_change(asked.context, context(), t);
    t << " while the move was being checked: send it again";
    plans_.answer(false, RejectReason::wrong_state, t.view());
    return;
  }
  if (states_.fault() != FaultCode::none || states_.state() != CoreState::enabled ||
      hold_ != asked.from) {
    if (homing_.step() == Homing::to_safe_pose)
      end_homing("homed; the machine changed state before the move to the safe pose");
    plans_.answer(false, RejectReason::wrong_state,
                  "the machine changed state while the move was being checked; send it again");
    return;
  }
  move_segment_ = from_wire(r->segment);
  start_trajectory(SegmentWindow{&move_segment_, 1}, 1, false, r->feed_limit);
  ++motion_;
  states_.motion_started();
  source_ = Source::trajectory;
  log(text_of(r->text));
  plans_.answer(true, RejectReason::none, text_of(r->text));
}

void Core::finish_strategy_change(const PlanResult& r) {
  const PlanExchange::Asked& asked = plans_.asked();
  Text t;
  if (context() != asked.context) {
    describe_change(asked.context, context(), t);
    t << " while the rest of the motion was being checked: strategy unchanged, send it again";
    plans_.answer(false, RejectReason::wrong_state, t.view());
    return;
  }
  const bool same_motion = states_.state() == CoreState::moving && motion_ == asked.motion;
  if (same_motion) {
    if (!r.ok) {
      plans_.answer(false, r.reason, text_of(r.text));
      return;
    }
    t << "during the " << (trajectory_.program ? "program" : "move")
      << ", blended; its rest checked: peak ";
    t.fixed(r.peak_drive_force, 0) << " N";
    plans_.answer(true, RejectReason::none,
                  change_strategy(asked.strategy, asked.preload, t.view()).view());
    return;
  }
  const CoreState state = states_.state();
  if (states_.fault() == FaultCode::none &&
      (state == CoreState::enabled || state == CoreState::jogging)) {
    // The motion ended before its rest was checked: what remains is what a change at rest
    // meets, so the change is made as at rest, whatever the verdict on the motion that ended.
    plans_.answer(true, RejectReason::none,
                  change_strategy(asked.strategy, asked.preload,
                                  "at rest: the motion ended before its rest was checked")
                      .view());
    return;
  }
  // A stop or a fault cancels the check (cancel_plan): not reached, kept as a refusal.
  t << "the machine is " << state_name(state) << ": strategy unchanged";
  plans_.answer(false, RejectReason::wrong_state, t.view());
}

Core::Text Core::change_strategy(Strategy strategy, double preload, std::string_view how) {
  controller_.select_strategy(strategy, preload);
  publisher_.status_changed();
  Text t;
  t << "strategy " << strategy_name(strategy) << ", preload ";
  t.fixed(preload, 1) << " N";
  if (!how.empty()) t << " " << how;
  log(t.view());
  return t;
}

}  // namespace archi

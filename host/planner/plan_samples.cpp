// The passes over a plan's samples: each makes them with the one generator (sampling.hpp),
// so the samples written are the samples measured, and none holds them all.
#include "plan.hpp"

namespace rig {

Expected<bool> measure_samples(Plan &plan, PredictServo predict) {
    const Task &task = plan.task;
    SampleGenerator samples(task.arm, plan.path, plan.law, task.sample_period);
    Measurer measurer(task, plan.path, task.sample_period);
    EventPlacer events(task, plan.path);
    std::optional<ServoPredictor> servo;
    if (task.servo && predict == PredictServo::from_task_model)
        servo.emplace(task, plan.path, *task.servo, task.sample_period);
    SampleDigest digest;
    plan.samples_finite = true;
    Sample x;
    for (std::size_t k = 0; k < samples.count(); ++k) {
        if (auto r = samples.next(x); !r)
            return r.error();
        measurer.add(x);
        events.add(x.s);
        if (servo)
            servo->add(x);
        digest.add(x);
        plan.samples_finite = plan.samples_finite && x.q.allFinite();
    }
    plan.sample_count = samples.count();
    plan.sample_digest = digest.value;
    plan.measures = measurer.finish();
    plan.events = events.finish();
    if (servo)
        plan.servo = servo->finish();
    return true;
}

PlanSamples::PlanSamples(const Plan &plan)
    : plan_(plan), samples_(plan.task.arm, plan.path, plan.law, plan.task.sample_period) {}

const Sample &PlanSamples::next() {
    if (auto r = samples_.next(sample_); !r && !error_)
        error_ = r.error();
    digest_.add(sample_);
    return sample_;
}

Expected<bool> PlanSamples::check() const {
    if (error_)
        return *error_;
    if (samples_.count() != plan_.sample_count || digest_.value != plan_.sample_digest)
        return Error{"sampling", "the samples made to be written differ from the samples "
                                 "measured (their digest): nothing was written"};
    return true;
}

Expected<SampledTrajectory> samples_of(const Plan &plan) {
    return sample_time_law(plan.task.arm, plan.path, plan.law, plan.task.sample_period);
}

} // namespace rig

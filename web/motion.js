// A planned motion as a function of time: the answer's trajectory (docs/spec.md 10.4) when it has one, else its
// waypoints at uniform timing. Between samples the 3 n actuator lengths of an arm of n sections move linearly
// (docs/spec.md 10.1).

// Without a trajectory every waypoint step takes the same time: 0.25 s, less for long answers (IK's
// hundreds of iterates) so that no motion plays longer than 10 s.
const UNIFORM_SEGMENT_S = 0.25, UNIFORM_MAX_S = 10;

export class Motion {
  // times: increasing seconds; samples: arrays of 3 n lengths (s1.l1, s1.l2, s1.l3, ..., sn.l3).
  constructor(times, samples, timed) {
    this.times = times;
    this.samples = samples;
    this.timed = timed;
  }

  static fromAnswer(answer) {
    const traj = answer && answer.trajectory;
    if (traj && Array.isArray(traj.points) && traj.points.length > 0)
      return new Motion(traj.points.map((p) => p.t), traj.points.map((p) => p.lengths), true);
    const wps = answer && answer.waypoints;
    if (!Array.isArray(wps) || wps.length === 0) return null;
    const step = Math.min(UNIFORM_SEGMENT_S, UNIFORM_MAX_S / Math.max(wps.length - 1, 1));
    return new Motion(wps.map((_, i) => i * step), wps.map((w) => w.lengths.flat()), false);
  }

  get duration() {
    return this.times[this.times.length - 1];
  }

  // [[l1, l2, l3] per section] at time t (clamped to the motion).
  at(t) {
    const ts = this.times;
    let hi = ts.findIndex((x) => x >= t);
    if (hi <= 0) return unflatten(this.samples[hi === 0 ? 0 : ts.length - 1]);
    const lo = hi - 1, span = ts[hi] - ts[lo];
    const u = span > 0 ? (t - ts[lo]) / span : 1;
    const a = this.samples[lo], b = this.samples[hi];
    return unflatten(a.map((x, k) => x + u * (b[k] - x)));
  }
}

function unflatten(flat) {
  const out = [];
  for (let k = 0; k < flat.length; k += 3) out.push(flat.slice(k, k + 3));
  return out;
}

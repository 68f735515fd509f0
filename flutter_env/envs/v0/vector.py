"""A batched vector env of N airfoils (the ``vector_entry_point`` of
``AirfoilFlutter-v0`` and ``AirfoilFlutterForcing-v0``) and an adapter to
stable-baselines3's VecEnv interface.

:class:`AirfoilFlutterVectorEnv` steps N copies of :class:`AirfoilFlutterEnv`
(same arguments, per-env seeds and per-env U∞ / E draws) in one call of the
compiled stepper per control step (:mod:`flutter_env.models.quasi_steady.stepper`): every
substep of every env, in blocks of envs on numba's threads, with the fast
engine's low-rank update against the shared undeformed factorisation, the
forces, leapfrog, the lift, the model's checks and the admissible set; then
the rewards, observations and infos of the control step as arrays.

What still loops over environments, and when:

* reset (a new episode's start state, operating point, parameter draws): per
  env, through the env's own :class:`AirfoilFlutterEnv` (so the starts are the
  single env's, seed for seed);
* an env whose update the stepper's guard refuses (capacitance condition,
  backward error, a cusp, or a point exactly at rest): that env's remaining
  substeps are taken by its own model (which solves the refused substep
  exactly and continues as the single env would);
* the message of a termination (the model's and the admissible set's words,
  formatted by their own code) and the control-step summary (mean lift,
  force, power, cost) of an env that terminated within the step;
* observation noise (drawn from each env's own ``np_random``, when
  ``observation_noise > 0``);
* configurations the compiled stepper does not cover (``solver="dense"``,
  ``speed="velocity"``): then every env's substeps are its own model's
  ``advance`` (correct, not fast).

The trajectories equal N single envs' with the same seeds to rounding
(tests/test_vector_env.py).

Autoreset: ``AutoresetMode.NEXT_STEP`` (Gymnasium's default). The step after
an episode ends resets that env (its action is ignored) and returns the new
episode's first observation, reward 0, terminated = truncated = False and
the reset's info. ``reset(options={"reset_mask": mask})`` resets only the
envs of the mask (the others keep their state and get no info).
Truncation by ``max_episode_steps`` (the registered 400, passed by
``gym.make_vec``) is done here, as the TimeLimit wrapper does for one env.
"""

from __future__ import annotations

import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ...models.quasi_steady import ModelState
from ...models.quasi_steady import stepper as stp
from ..base import reset_mask, vector_seeds
from . import control as ctl
from .env import DEFAULT_MAX_EPISODE_STEPS, AirfoilFlutterEnv

__all__ = ["AirfoilFlutterVectorEnv", "SB3VecEnvAdapter", "make_sb3_vec_env"]  # noqa: F822 (SB3VecEnvAdapter: lazy)


def _masked(info: dict, key: str, values, mask: np.ndarray) -> None:
    info[key] = values
    info["_" + key] = mask.copy()


class AirfoilFlutterVectorEnv(VectorEnv):
    """N airfoil-flutter envs stepped together (see the module docstring).

    Parameters
    ----------
    num_envs : int
    max_episode_steps : int or None
        Truncate an episode after this many control steps (None: never).
    **kwargs
        Arguments of :class:`AirfoilFlutterEnv`, the same for every env
        (``render_mode`` must be None).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS, **kwargs):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector env does not render; make single envs for frames")
        if max_episode_steps is not None and (isinstance(max_episode_steps, bool) or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps must be None or an integer >= 1, got {max_episode_steps!r}")
        self.num_envs = N = int(num_envs)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.envs = [AirfoilFlutterEnv(**kwargs) for _ in range(N)]
        e0 = self.envs[0]
        self.render_mode = None
        self.single_observation_space = e0.observation_space
        self.single_action_space = e0.action_space
        self.observation_space = batch_space(e0.observation_space, N)
        self.action_space = batch_space(e0.action_space, N)
        cfg = e0.config
        self.config = cfg
        self.control = e0.control
        self.substeps = e0.substeps
        self.k = k = e0.n_points
        self.scales = e0.scales
        self.F_max = e0.F_max
        self.c_max = e0.c_max
        self.tangential = e0.tangential
        self.limit = e0.observation_limit
        self.include_lift_gain = e0.include_lift_gain
        self.noise = e0.observation_noise
        self.weight = e0.control_cost_weight
        self.penalty = e0.termination_penalty
        self._dt = cfg.dt
        self._xi_star = cfg.airfoil.nodes[np.asarray(cfg.moving_indices)].copy()
        # the compiled stepper's arrays (built at the first reset, from env 0's model) or, for
        # configurations it does not cover, plain arrays that each env's model steps
        self._run = None
        self.batched = True
        n1 = cfg.airfoil.nodes.size
        self._xi = np.tile(self._xi_star, (N, 1))
        self._v = np.zeros((N, k), dtype=complex)
        self._gamma = np.zeros((N, n1))
        self._phi_pts = np.zeros((N, k))
        self._dphi_pts = np.zeros((N, k))
        self._lift = np.zeros(N)
        self._nstep = np.zeros(N, dtype=np.int64)
        self._U = np.full(N, cfg.U_inf)
        self._E = np.full(N, cfg.E)
        self._phi_eq = np.zeros((N, k))
        self._steady = np.ones(N)
        self._t0 = np.zeros(N)
        self._lift_sum = np.zeros(N)
        self._lift_count = np.zeros(N, dtype=np.int64)
        self._last_gain = np.zeros(N)
        self._elapsed = np.zeros(N, dtype=np.int64)
        self._autoreset = np.zeros(N, dtype=bool)
        self._was_reset = False

    # -- reset ----------------------------------------------------------------------

    def _seeds(self, seed):
        return vector_seeds(seed, self.num_envs)

    def _stepper(self, model):
        """The compiled stepper's arrays for the N envs (None: not supported)."""
        if self._run is None and self.batched:
            if not model.compiled:
                self.batched = False
                return None
            try:
                run = stp.Run(model, self.num_envs)
            except ValueError:
                self.batched = False
                return None
            sc = self.scales
            run.set_admissible(self.limit, sc.velocity, sc.phi, sc.dphi_dt)
            # the env's state arrays are the stepper's
            self._xi, self._v, self._gamma = run.xi, run.v, run.gamma
            self._phi_pts, self._dphi_pts, self._lift, self._nstep = run.phi_pts, run.dphi_pts, run.lift, run.nstep
            self._phi_eq = run.phi_eq
            self._run = run
        return self._run

    def _load(self, j: int) -> dict:
        """Copy env j's state (after its reset) into the arrays; its reset info."""
        env = self.envs[j]
        st, op = env.model.state, env.op
        run = self._stepper(env.model)
        cfg = env.model.config
        if run is not None:
            run.set_parameters(j, cfg)
            run.load(j, st)
        else:
            self._put(j, st)
        self._U[j], self._E[j] = cfg.U_inf, cfg.E
        self._phi_eq[j] = op.phi_eq
        self._steady[j] = op.steady_lift
        self._t0[j] = st.t
        self._lift_sum[j] = 0.0
        self._lift_count[j] = 0
        self._last_gain[j] = env._last_gain
        self._elapsed[j] = 0
        self._autoreset[j] = False
        return env._info(
            st, st.lift, env._last_gain, np.zeros(self.k, dtype=complex), np.zeros(self.k), np.zeros(self.k)
        )

    def _put(self, j, st: ModelState):
        self._xi[j], self._v[j], self._gamma[j] = st.xi, st.v_half, st.gamma
        self._phi_pts[j], self._dphi_pts[j] = st.phi_points, st.dphi_dt_points
        self._lift[j], self._nstep[j] = st.lift, st.n

    def _state(self, j: int) -> ModelState:
        """Env j's ModelState from the arrays."""
        if self._run is not None:
            return self._run.state(j, ModelState, self._dt)
        n = int(self._nstep[j])
        return ModelState(
            t=n * self._dt,
            n=n,
            xi=self._xi[j].copy(),
            v_half=self._v[j].copy(),
            gamma=self._gamma[j].copy(),
            phi_points=self._phi_pts[j].copy(),
            dphi_dt_points=self._dphi_pts[j].copy(),
            phi_nodes=None,
            dphi_dt_nodes=None,
            lift=float(self._lift[j]),
        )

    def _reset_envs(self, idx, seeds, options):
        """Reset the envs ``idx``; their first observations (the env's own, noise
        included) in a (N, obs) array (other rows 0), the stacked infos, the mask."""
        infos = [None] * self.num_envs
        obs = np.zeros((self.num_envs,) + self.single_observation_space.shape, dtype=np.float32)
        for j in idx:
            obs[j], _ = self.envs[j].reset(seed=seeds[j], options=options)
            infos[j] = self._load(j)
            infos[j]["episode_mean_lift_gain"] = 0.0
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[list(idx)] = True
        return obs, self._stack_infos(infos, mask), mask

    def reset(self, *, seed=None, options=None):
        """Reset every env (or those of ``options["reset_mask"]``); ``seed``: None,
        an int (env j gets seed + j) or a list of per-env seeds."""
        options = {} if options is None else dict(options)
        mask = options.pop("reset_mask", None)
        seeds = self._seeds(seed)
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            super().reset(seed=int(seed))
        mask = reset_mask(mask, self.num_envs)
        if mask is None:
            idx = range(self.num_envs)
        else:
            if not self._was_reset and not mask.all():
                raise ValueError("the first reset must reset every env (reset_mask all True)")
            idx = np.flatnonzero(mask).tolist()
        obs_r, info, reset = self._reset_envs(idx, seeds, options or None)
        self._was_reset = True
        obs = self._observations(np.zeros(self.num_envs, dtype=bool))
        obs[reset] = obs_r[reset]
        return obs, info

    # -- step -------------------------------------------------------------------------

    def _controls(self, actions):
        a = ctl.check_action(actions, (self.num_envs,) + self.single_action_space.shape, name="actions")
        N, k = self.num_envs, self.k
        if self.control == "damping":
            return ctl.damping_from_action(a, self.c_max), None, a
        op = self.envs[0].nominal  # the actuator axes are geometric: the same for every env and U
        if self.tangential:
            a2 = a.reshape(N, k, 2)
            F = self.F_max * (a2[:, :, 0] * op.inward_normal + a2[:, :, 1] * op.tangent)
        else:
            F = self.F_max * a * op.inward_normal
        return np.zeros((N, k)), F, a

    def _termination(self, j, reason, message, failed):
        """(reason, message) of env j's termination, in the single env's words."""
        if reason == "admissible":
            env = self.envs[j]
            lim = self.limit
            why = ctl.admissibility(failed, env.op, self.scales, lim) or (
                f"observation_limit: a scaled quantity is at the limit ±{lim:g} at t = {failed.t:.6g}"
            )
            return why.split(":", 1)[0], why
        return reason, message

    def _substeps_by_models(self, idx, c, F, lifts, vh, n_done, reason, message, start=None):
        """The envs ``idx`` take their (remaining) substeps through their own
        models' ``advance`` (start: substeps already done, per env)."""
        S = self.substeps
        sc = self.scales
        for j in idx:
            j = int(j)
            s0 = 0 if start is None else int(start[j])
            env = self.envs[j]
            model = env.model
            model.state = self._state(j)
            admissible = (self.limit, sc.velocity, sc.phi, sc.dphi_dt, env.op.phi_eq)
            res = model.advance(
                S - s0,
                damping=None if F is not None else c[j],
                force=None if F is None else F[j],
                admissible=admissible,
            )
            nd = res.n_done
            lifts[j, s0 : s0 + nd] = res.lift
            vh[j, s0 + 1 : s0 + 1 + nd] = res.v_half
            n_done[j] = s0 + nd
            if res.status != "ok":
                reason[j], message[j] = self._termination(j, res.reason, res.message, res.failed_state)
            if self._run is not None:
                self._run.load(j, model.state)
            else:
                self._put(j, model.state)

    def step(self, actions):
        if not self._was_reset:
            raise ResetNeeded("call reset() before step()")
        N, S, k = self.num_envs, self.substeps, self.k
        c, F, _ = self._controls(actions)
        resetting = self._autoreset.copy()
        active = ~resetting
        start_n0 = self._nstep == 0
        lifts = np.zeros((N, S))
        vh = np.zeros((N, S + 1, k), dtype=complex)
        vh[:, 0] = self._v
        n_done = np.zeros(N, dtype=np.int64)
        reason = np.full(N, None, dtype=object)
        message = np.full(N, None, dtype=object)
        run = self._run
        with np.errstate(all="ignore"):
            if run is None:
                self._substeps_by_models(np.flatnonzero(active), c, F, lifts, vh, n_done, reason, message)
            else:
                run.damping[:] = c
                run.force[:] = 0.0 if F is None else F
                run.run(S, active)
                nd = run.n_done.copy()
                for j in np.flatnonzero(active):
                    m = nd[j]
                    lifts[j, :m] = run.rec_lift[j, :m]
                    vh[j, 1 : m + 1] = run.rec_v[j, :m]
                n_done[active] = nd[active]
                code = run.status
                failed_envs = np.flatnonzero(active & (code != stp.STATUS_OK) & (code != stp.STATUS_FALLBACK))
                for j in failed_envs:
                    model = self.envs[j].model
                    failed = model._failed_state(run, j)
                    why = model._failure(int(code[j]), run, failed, j)
                    reason[j], message[j] = self._termination(j, why[0], why[1], failed)
                fallback = np.flatnonzero(active & (code == stp.STATUS_FALLBACK))
                if fallback.size:
                    self._substeps_by_models(fallback, c, F, lifts, vh, n_done, reason, message, start=n_done)
        terminated = (reason != None) & ~resetting  # noqa: E711
        # the control-step summary, batched for the envs that ran all substeps
        full = ~resetting & (n_done == S)
        mean_lift = np.where(n_done > 0, 0.0, self._lift)
        mean_force = np.zeros((N, k), dtype=complex)
        mean_power = np.zeros((N, k))
        cost = np.zeros(N)
        if full.any():
            mean_lift[full] = lifts[full].mean(axis=1)
            vhf = vh[full]
            vc = 0.5 * (vhf[:, :-1] + vhf[:, 1:])
            n0 = start_n0[full]
            vc[n0, 0] = vhf[n0, 0]
            app = -c[full][:, None, :] * vc if F is None else np.broadcast_to(F[full][:, None, :], vc.shape)
            mean_force[full] = app.mean(axis=1)
            mean_power[full] = (np.conj(app) * vc).real.mean(axis=1)
            cost[full] = (app.real**2 + app.imag**2).reshape(app.shape[0], -1).mean(axis=1) / self.F_max**2
        for j in np.flatnonzero(~resetting & ~full & (n_done > 0)):
            nd = n_done[j]
            mean_lift[j] = float(np.mean(lifts[j, :nd]))
            vv = vh[j, : nd + 1]
            vc = 0.5 * (vv[:-1] + vv[1:])
            if start_n0[j]:
                vc[0] = vv[0]
            app = -c[j] * vc if F is None else np.broadcast_to(F[j], vc.shape)
            mean_force[j] = app.mean(axis=0)
            mean_power[j] = (np.conj(app) * vc).real.mean(axis=0)
            cost[j] = float((app.real**2 + app.imag**2).mean()) / self.F_max**2
        gain = (mean_lift - self._steady) / np.abs(self._steady)
        reward = gain - self.weight * cost
        reward = np.where(terminated, reward - self.penalty, reward)
        step_sum = np.where(n_done == S, lifts.sum(axis=1), 0.0)
        for j in np.flatnonzero(~resetting & (n_done < S) & (n_done > 0)):
            step_sum[j] = float(np.sum(lifts[j, : n_done[j]]))
        stepped = ~resetting
        self._lift_sum[stepped] += step_sum[stepped]
        self._lift_count[stepped] += n_done[stepped]
        self._last_gain[stepped] = gain[stepped]
        self._elapsed[stepped] += 1
        truncated = stepped & (
            np.zeros(N, dtype=bool) if self.max_episode_steps is None else self._elapsed >= self.max_episode_steps
        )
        obs = self._observations(stepped)
        # info
        cnt = np.maximum(self._lift_count, 1)
        ep_gain = np.where(self._lift_count > 0, (self._lift_sum / cnt - self._steady) / np.abs(self._steady), 0.0)
        info = {}
        if stepped.any():
            xi = self._xi
            fields = {
                "lift": mean_lift,
                "lift_gain": gain,
                "steady_lift": self._steady.copy(),
                "displacement": xi - self._xi_star,
                "velocity": self._v.copy(),
                "phi": self._phi_pts.copy(),
                "dphi_dt": self._dphi_pts.copy(),
                "force": mean_force,
                "damping": c.copy() if F is None else np.zeros((N, k)),
                "actuator_power": mean_power,
                "U_inf": self._U.copy(),
                "E": self._E.copy(),
                "time": self._nstep * self._dt - self._t0,
                "reward_lift": gain,
                "reward_control": -self.weight * cost,
                "episode_mean_lift_gain": ep_gain,
            }
            for key, val in fields.items():
                _masked(info, key, val, stepped)
            if terminated.any():
                _masked(info, "termination_reason", np.where(terminated, reason, None), terminated)
                _masked(info, "termination_message", np.where(terminated, message, None), terminated)
        rewards = np.where(resetting, 0.0, reward)
        if resetting.any():
            idx = np.flatnonzero(resetting).tolist()
            obs_r, rinfo, _ = self._reset_envs(idx, [None] * N, None)
            obs[resetting] = obs_r[resetting]
            for key, val in rinfo.items():
                if key.startswith("_"):
                    continue
                if key in info:
                    msk = rinfo["_" + key].reshape((N,) + (1,) * (np.ndim(val) - 1))
                    info[key] = np.where(msk, val, info[key])
                    info["_" + key] = info["_" + key] | rinfo["_" + key]
                else:
                    info[key] = val
                    info["_" + key] = rinfo["_" + key]
        terminated = terminated & stepped
        self._autoreset = terminated | truncated
        return obs, rewards, terminated, truncated, info

    # -- helpers --------------------------------------------------------------------

    def _observations(self, noisy: np.ndarray) -> np.ndarray:
        """The observations (AirfoilFlutterEnv._observation, batched); noise only
        in the rows ``noisy``, from each env's own generator, as the single env draws it."""
        sc = self.scales
        d = (self._xi - self._xi_star) / sc.displacement
        v = self._v / sc.velocity
        phi = (self._phi_pts - self._phi_eq) / sc.phi
        dphi = self._dphi_pts / sc.dphi_dt
        per = np.stack([d.real, d.imag, v.real, v.imag, phi, dphi], axis=2).reshape(self.num_envs, -1)
        if self.include_lift_gain:
            g = np.clip(self._last_gain / sc.lift_gain, -self.limit, self.limit)
            per = np.concatenate([per, g[:, None]], axis=1)
        if self.noise > 0:
            low, high = self.envs[0]._obs_low, self.envs[0]._obs_high
            for j in np.flatnonzero(noisy):
                env = self.envs[j]
                per[j] = np.clip(per[j] + self.noise * env.np_random.standard_normal(per.shape[1]), low, high)
        return per.astype(np.float32)

    def _stack_infos(self, infos: list, mask: np.ndarray) -> dict:
        out = {}
        ref = next((x for x in infos if x is not None), None)
        if ref is None:
            return out
        for key, val in ref.items():
            arr = np.asarray(val)
            buf = np.zeros((self.num_envs,) + arr.shape, dtype=arr.dtype)
            for j, x in enumerate(infos):
                if x is not None:
                    buf[j] = x[key]
            out[key] = buf
            out["_" + key] = mask.copy()
        return out

    def close_extras(self, **kwargs):
        for env in self.envs:
            env.close()

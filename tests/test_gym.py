"""it2fpid.gym: the gymnasium environment of the Y6, its checks and its policies."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import it2fpid  # noqa: E402
import it2fpid.gym as y6gym  # noqa: E402

SHORT = {"n_waypoints": 2, "hover_time": 1.0}


def run(env, policy, seed=0):
    """An episode: the infos' true positions, the actions, the return and the last flags."""
    obs, info = env.reset(seed=seed)
    if policy is not None:
        policy.reset()
    positions, actions, total = [info["position"]], [], 0.0
    while True:
        a = policy(obs) if policy is not None else env.action_space.sample()
        obs, r, terminated, truncated, info = env.step(a)
        positions.append(info["position"])
        actions.append(a)
        total += r
        if terminated or truncated:
            return np.array(positions), np.array(actions), total, terminated, truncated, info


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"course": "hover", "duration": 1.0},
        {"course": "random"},
        {"action": "velocity_yaw"},
        {"action": "thrust_rates"},
        {"action": "thrust_rates", "course": "hover", "noise": "consumer", "wind": "light"},
    ],
)
def test_gymnasium_env_checker_passes_without_a_warning(options):
    env = gymnasium.make(y6gym.ENV_ID, **options)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_make_vec_in_sync_mode_steps_every_env():
    envs = gymnasium.make_vec(y6gym.ENV_ID, num_envs=3, vectorization_mode="sync", **SHORT)
    obs, info = envs.reset(seed=5)
    assert obs.shape == (3, 21)
    for _ in range(3):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    assert reward.shape == (3,) and np.all(np.isfinite(reward))
    envs.close()


@pytest.mark.parametrize("action", ["velocity", "thrust_rates"])
def test_reset_with_a_seed_is_reproducible_bit_for_bit(action):
    env = gymnasium.make(
        y6gym.ENV_ID, course="random", noise="consumer", wind="light", action=action
    ).unwrapped
    first = []
    for _ in range(2):
        obs, info = env.reset(seed=42)
        env.action_space.seed(3)
        steps = [(obs, info)]
        for _ in range(20):
            obs, _, _, _, info = env.step(env.action_space.sample())
            steps.append((obs, info))
        first.append(steps)
    for (o1, i1), (o2, i2) in zip(*first):
        assert o1.tobytes() == o2.tobytes()
        assert i1.keys() == i2.keys()
        for k in i1:
            assert np.asarray(i1[k]).tobytes() == np.asarray(i2[k]).tobytes(), k
    # another seed, another course and other sensor errors
    other, _ = env.reset(seed=43)
    assert other.tobytes() != first[0][0][0].tobytes()


def test_the_observation_layout_is_what_the_position_controller_sees():
    env = y6gym.Y6Env(**SHORT)
    obs, info = env.reset(seed=0)
    lay = y6gym.OBSERVATION_LAYOUT
    assert np.array_equal(obs[lay["position_error"]], info["reference"] - info["position"])
    assert np.array_equal(obs[lay["rotation"]], np.eye(3).ravel())
    assert obs.dtype == np.float64 and obs.shape == env.observation_space.shape


def test_truncation_at_the_duration():
    env = y6gym.Y6Env(course="hover", duration=0.05)
    env.reset(seed=0)
    flags = [env.step(np.zeros(3))[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3))


def test_termination_when_the_vehicle_leaves_the_envelope_or_crashes():
    # full speed sideways: out of the course's box by more than the margin
    env = y6gym.Y6Env(course="hover", duration=10.0, margin=0.5)
    env.reset(seed=0)
    for _ in range(1000):
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0, 0.0]))
        if terminated:
            break
    assert terminated and not truncated
    assert info["termination"].startswith("left the envelope")
    assert reward < -env.termination_penalty
    # full speed down: the ground
    env = y6gym.Y6Env(course="hover", duration=10.0)
    env.reset(seed=0)
    for _ in range(1000):
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0, -1.0]))
        if terminated:
            break
    assert terminated and info["termination"].startswith("crashed")
    assert info["position"][2] < 0


def test_the_env_pickles_and_continues_identically():
    env = y6gym.Y6Env(course="random", noise="consumer", **{"n_waypoints": 2})
    env.reset(seed=7)
    env.action_space.seed(1)
    for _ in range(30):
        env.step(env.action_space.sample())
    copy = pickle.loads(pickle.dumps(env))
    for _ in range(30):
        a = env.action_space.sample()
        o1, r1, t1, u1, i1 = env.step(a)
        o2, r2, t2, u2, i2 = copy.step(a)
        assert o1.tobytes() == o2.tobytes() and r1 == r2 and (t1, u1) == (t2, u2)
        assert i1["position"].tobytes() == i2["position"].tobytes()
    # and the copy's next episode is the original's
    assert env.reset()[0].tobytes() == copy.reset()[0].tobytes()


def test_bad_options_name_the_parameter():
    with pytest.raises(TypeError, match="colour"):
        y6gym.Y6Env(colour="red")
    with pytest.raises(ValueError, match="course"):
        y6gym.Y6Env(course="moon")
    with pytest.raises(ValueError, match="action.*velocity.*velocity_yaw.*thrust_rates"):
        y6gym.Y6Env(action="thrust")
    with pytest.raises(ValueError, match="control_dt"):
        y6gym.Y6Env(control_dt=0.0105)
    with pytest.raises(ValueError, match="max_speed"):
        y6gym.Y6Env(max_speed=-1.0)
    with pytest.raises(ValueError, match="max_rate"):
        y6gym.Y6Env(action="thrust_rates", max_rate=0.0)
    with pytest.raises(TypeError, match="effort_weight"):
        y6gym.Y6Env(effort_weight="a lot")
    with pytest.raises(ValueError, match="n_waypoints"):
        y6gym.Y6Env(course="hover", n_waypoints=3)
    with pytest.raises(ValueError, match="wind"):
        y6gym.Y6Env(wind="hurricane")
    with pytest.raises(ValueError, match="noise"):
        y6gym.Y6Env(noise={"position": -1.0})
    with pytest.raises(ValueError, match="course_box"):
        y6gym.Y6Env(course="random", course_box=((0, 0, 0), (-1, 1, 1)))
    with pytest.raises(TypeError, match="kp"):
        it2fpid.Stepper(kp=1.0)


def test_a_nan_action_is_a_value_error_and_the_episode_goes_on():
    env = y6gym.Y6Env(**SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(4))
    obs, *_ = env.step(np.zeros(3))
    assert np.all(np.isfinite(obs))
    # the core refuses it too, naming it
    with pytest.raises(ValueError, match="action"):
        it2fpid.Stepper(**SHORT).step(0.0, float("inf"), 0.0)


def test_actions_outside_the_box_are_clipped():
    a, b = y6gym.Y6Env(**SHORT), y6gym.Y6Env(**SHORT)
    a.reset(seed=0)
    b.reset(seed=0)
    oa = a.step(np.array([5.0, -3.0, 0.5]))[0]
    ob = b.step(np.array([1.0, -1.0, 0.5]))[0]
    assert oa.tobytes() == ob.tobytes()


def test_the_fuzzy_pid_policy_flies_fly_bit_for_bit():
    # the calibrated preset's course and gains in calm air with exact sensors: the policy
    # reads e and v_ref - v from the observation as fly's position controller computes them,
    # and the velocity over max_speed = 4 (a power of two) scales back exactly
    env = gymnasium.make(y6gym.ENV_ID).unwrapped
    positions, actions, total, terminated, truncated, _ = run(env, y6gym.FuzzyPIDPolicy(0.5, 0.5))
    assert truncated and not terminated and total < 0
    flight = it2fpid.fly(0.5, 0.5, preset="calibrated")
    n = len(flight["t"])
    assert positions[:n].tobytes() == flight["position"].tobytes()
    assert (actions[:n] * env.max_speed).tobytes() == flight["desired_velocity"].tobytes()
    log = env.flight_log()
    for key, column in log.items():
        assert column.tobytes() == flight[key][: len(column)].tobytes(), key


def test_the_policies_fly_fly_on_a_short_course_bit_for_bit():
    env = y6gym.Y6Env(reference="step", **SHORT)
    positions, *_ = run(env, y6gym.FuzzyPIDPolicy(0.3, 0.7))
    flight = it2fpid.fly(0.3, 0.7, preset="calibrated", reference="step", **SHORT)
    n = len(flight["t"])
    assert positions[:n].tobytes() == flight["position"].tobytes()
    positions, *_ = run(env, y6gym.PIDPolicy(1.0, 0.1, 0.2))
    flight = it2fpid.fly(
        0.5,
        0.5,
        controller="pid",
        pid_gains=(1.0, 0.1, 0.2),
        preset="calibrated",
        reference="step",
        **SHORT,
    )
    assert positions[:n].tobytes() == flight["position"].tobytes()


def test_the_fuzzy_pid_policy_of_an_fls_system_flies_fly_bit_for_bit():
    from it2fpid import fls

    sets = {
        "N": fls.gauss(-1.0, (0.4, 0.6)),
        "Z": fls.gauss(0.0, (0.4, 0.6)),
        "P": fls.gauss(1.0, (0.4, 0.6)),
    }
    names = ["N", "Z", "P"]
    rules = [
        f"if e is {a} and de is {b} then u = {(i + j - 2) / 2}"
        for i, a in enumerate(names)
        for j, b in enumerate(names)
    ]
    tsk = fls.TSK({"e": sets, "de": sets}, rules)
    env = y6gym.Y6Env(reference="step", **SHORT)
    positions, *_ = run(env, y6gym.FuzzyPIDPolicy(system=tsk))
    flight = it2fpid.fly(system=tsk, preset="calibrated", reference="step", **SHORT)
    n = len(flight["t"])
    assert positions[:n].tobytes() == flight["position"].tobytes()
    # not the paper's map: another flight
    other = it2fpid.fly(0.5, 0.5, preset="calibrated", reference="step", **SHORT)
    assert positions[:n].tobytes() != other["position"].tobytes()
    with pytest.raises(ValueError, match="system"):
        y6gym.FuzzyPIDPolicy(0.5, 0.5, system=tsk)


def test_the_fuzzy_pid_policy_flies_fly_with_noise_through_the_same_streams():
    env = y6gym.Y6Env(noise="consumer", **SHORT)
    obs, info = env.reset(seed=0, options={"seed": 11, "run": 2})
    policy = y6gym.FuzzyPIDPolicy(0.5, 0.5)
    positions = [info["position"]]
    for _ in range(200):
        obs, _, _, _, info = env.step(policy(obs))
        positions.append(info["position"])
    flight = it2fpid.fly(0.5, 0.5, preset="calibrated", noise="consumer", seed=11, run=2, **SHORT)
    assert np.array(positions).tobytes() == flight["position"][:201].tobytes()


@pytest.mark.parametrize("action", ["velocity", "velocity_yaw", "thrust_rates"])
def test_the_native_vector_env_is_n_single_envs_bit_for_bit(action):
    # short episodes, so that the autoreset comes round; noise and wind: the streams of each
    # environment's seed; one vehicle pushed out of its envelope, so that one terminates
    options = {"course": "hover", "duration": 0.3, "noise": "consumer", "wind": "light"}
    options.update(action=action, margin=0.05)
    n = 3
    envs = gymnasium.make_vec(
        y6gym.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **options
    )
    assert isinstance(envs.unwrapped, y6gym.Y6VectorEnv)
    singles = [y6gym.Y6Env(**options) for _ in range(n)]
    obs, infos = envs.reset(seed=10)
    for i, env in enumerate(singles):
        o, info = env.reset(seed=10 + i)
        assert o.tobytes() == obs[i].tobytes()
        assert info["position"].tobytes() == infos["position"][i].tobytes()
    rng = np.random.default_rng(0)
    ended = [False] * n
    seen_end = set()
    for _ in range(80):
        actions = rng.uniform(-0.3, 0.3, size=envs.action_space.shape)
        actions[0, 0] = 1.0
        obs, rewards, terminated, truncated, infos = envs.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:
                o, _ = env.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, info = env.step(actions[i])
                assert info["tracking_error"] == infos["tracking_error"][i]
                if te:
                    assert infos["termination"][i] == info["termination"]
            assert o.tobytes() == obs[i].tobytes()
            assert (r, te, tr) == (rewards[i], terminated[i], truncated[i])
            ended[i] = te or tr
            if te or tr:
                seen_end.add("terminated" if te else "truncated")
    assert seen_end == {"terminated", "truncated"}
    envs.close()


def test_the_vector_env_refuses_a_random_course_and_bad_actions():
    with pytest.raises(ValueError, match="random"):
        y6gym.Y6VectorEnv(2, course="random")
    envs = y6gym.Y6VectorEnv(2, **SHORT)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        envs.step(np.full((2, 3), np.nan))
    with pytest.raises(ValueError, match="action"):
        envs.step(np.zeros(3))


def test_the_yaw_action_turns_the_vehicle():
    env = y6gym.Y6Env(course="hover", duration=5.0, action="velocity_yaw")
    env.reset(seed=0)
    for _ in range(300):
        obs, *_ = env.step(np.array([0.0, 0.0, 0.0, 0.5]))
    # the body x axis (the rotation's first column) points along world y at yaw pi/2
    x_body = obs[y6gym.OBSERVATION_LAYOUT["rotation"]].reshape(3, 3)[:, 0]
    assert np.allclose(x_body, [0.0, 1.0, 0.0], atol=1e-2), x_body


# -- action="thrust_rates": collective thrust and body rates -------------------------------


def test_thrust_rates_zeros_hold_the_hover():
    # m g and no rates from the exact hover in calm air: the forces and moments balance, so
    # the vehicle stays where it started but for rounding
    env = y6gym.Y6Env(action="thrust_rates", course="hover", duration=3.0)
    obs, info = env.reset(seed=0)
    start = info["position"]
    for _ in range(300):
        obs, reward, terminated, truncated, info = env.step(np.zeros(4))
    assert truncated and not terminated and info["t"] == pytest.approx(3.0)
    assert np.max(np.abs(info["position"] - start)) < 1e-9, info["position"]
    assert np.max(np.abs(info["velocity"])) < 1e-9, info["velocity"]
    lay = y6gym.OBSERVATION_LAYOUT
    assert np.max(np.abs(obs[lay["rotation"]] - np.eye(3).ravel())) < 1e-12
    # no effort at the hover: the reward is the tracking error alone
    assert reward == -info["tracking_error"]


def test_thrust_rates_normalisation_and_effort():
    env = y6gym.Y6Env(action="thrust_rates", course="hover", duration=1.0)
    stepper = env._stepper
    assert env.hover_thrust == stepper.hover_thrust
    # the Y6's rotors at full speed give 2.08 m g: an action of 1 (2 m g) is not clipped
    assert 2.0 * env.hover_thrust < env.max_thrust < 2.1 * env.hover_thrust
    assert env.max_rate == 1.0
    env.reset(seed=0)
    a = np.array([0.25, -0.5, 0.125, 3.0])  # the last one clipped to 1
    _, reward, *_, info = env.step(a)
    thrust, rates = env.hover_thrust * 1.25, [-0.5, 0.125, 1.0]
    # the environment's step is the core's step_rates with the documented command
    env2 = y6gym.Y6Env(action="thrust_rates", course="hover", duration=1.0)
    env2.reset(seed=0)
    out = env2._stepper.step_rates(thrust, rates)
    assert out["position"].tobytes() == info["position"].tobytes()
    effort = 0.25**2 + 0.5**2 + 0.125**2 + 1.0
    assert reward == pytest.approx(-info["tracking_error"] - env.effort_weight * effort, rel=1e-12)


def test_a_body_rate_action_gives_that_body_rate():
    # full scale in roll: 1 rad/s; the rate loop's 31 ms lag and the motors' are long over
    # after 0.3 s
    env = y6gym.Y6Env(action="thrust_rates", course="hover", duration=1.0)
    env.reset(seed=0)
    for _ in range(30):
        obs, *_ = env.step(np.array([0.0, 1.0, 0.0, 0.0]))
    w = obs[y6gym.OBSERVATION_LAYOUT["angular_velocity"]]
    assert np.max(np.abs(w - [1.0, 0.0, 0.0])) < 1e-2, w
    # and the other way round in yaw (a 125 ms lag: 0.6 s is about five of them)
    env.reset(seed=0)
    for _ in range(60):
        obs, *_ = env.step(np.array([0.0, 0.0, 0.0, -0.5]))
    w = obs[y6gym.OBSERVATION_LAYOUT["angular_velocity"]]
    assert np.max(np.abs(w - [0.0, 0.0, -0.5])) < 1e-2, w


def test_thrust_rates_nan_actions_are_value_errors_and_the_episode_goes_on():
    env = y6gym.Y6Env(action="thrust_rates", course="hover", duration=1.0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.inf, 0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(3))
    obs, _, _, _, info = env.step(np.zeros(4))
    assert np.all(np.isfinite(obs)) and info["t"] == pytest.approx(0.01)


def test_the_core_refuses_bad_thrust_and_rates_naming_them():
    s = it2fpid.Stepper(n_waypoints=1, hover_time=1.0)
    for thrust in (-1.0, s.max_thrust * 1.001, float("nan")):
        with pytest.raises(ValueError, match="thrust"):
            s.step_rates(thrust, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="rates"):
        s.step_rates(s.hover_thrust, [0.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="rates"):
        s.step_rates(s.hover_thrust, [0.0, 0.0])
    assert s.time == 0.0
    assert s.step_rates(s.max_thrust, np.zeros(3))["t"] == pytest.approx(0.01)
    many = it2fpid.Steppers(2, n_waypoints=1, hover_time=1.0)
    bad = np.array([[s.hover_thrust, 0, 0, 0], [-1.0, 0, 0, 0]])
    with pytest.raises(ValueError, match=r"thrust\[1\]"):
        many.step_rates(bad, [True, True])
    # an inactive vehicle's row is not flown, so not checked
    out = many.step_rates(bad, [True, False])
    assert out["t"].tolist() == [pytest.approx(0.01), 0.0]


def test_thrust_rates_env_pickles_and_continues_identically():
    env = y6gym.Y6Env(action="thrust_rates", course="hover", noise="consumer", wind="light")
    env.reset(seed=7)
    env.action_space.seed(1)
    for _ in range(30):
        env.step(0.2 * env.action_space.sample())
    copy = pickle.loads(pickle.dumps(env))
    for _ in range(30):
        a = 0.2 * env.action_space.sample()
        o1, r1, t1, u1, i1 = env.step(a)
        o2, r2, t2, u2, i2 = copy.step(a)
        assert o1.tobytes() == o2.tobytes() and r1 == r2 and (t1, u1) == (t2, u2)
    # a stepper of velocity and rate periods mixed replays both kinds
    s = it2fpid.Stepper(n_waypoints=1, hover_time=1.0)
    s.step(0.1, 0.0, 0.2, 0.0)
    s.step_rates(s.hover_thrust * 1.05, [0.1, -0.2, 0.3])
    kinds = [kind for kind, _ in s.__getstate__()[2]]
    assert kinds == ["velocity", "thrust_rates"]
    c = pickle.loads(pickle.dumps(s))
    assert c.step(0.0, 0.0, 0.0)["observation"].tobytes() == (
        s.step(0.0, 0.0, 0.0)["observation"].tobytes()
    )
    with pytest.raises(ValueError, match="kind"):
        c.__setstate__((0, 0, [("jump", [0.0, 0.0, 0.0, 0.0])]))

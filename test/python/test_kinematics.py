"""Forward kinematics against baxter-kinematics.md §6, and IK round trips and refusals."""
import numpy as np
import pytest

from iropro.kinematics import ArmKinematics, IKError, quat_angle, rotation_matrix

# (left joints, right joints, hand origin (left), claw endpoint, vacuum endpoint, hand quat (left))
VECTORS = {
    "zero": ((0, 0, 0, 0, 0, 0, 0), (0, 0, 0, 0, 0, 0, 0),
             (0.7975, 0.9925, 0.3210), (0.9090, 1.1040, 0.3210), (0.8540, 1.0490, 0.3210),
             (-0.2706, 0.6533, 0.2706, 0.6533)),
    "neutral": ((0, -0.55, 0, 0.75, 0, 1.26, 0), (0, -0.55, 0, 0.75, 0, 1.26, 0),
                (0.6339, 0.8289, 0.2194), (0.6463, 0.8413, 0.0626), (0.6402, 0.8352, 0.1398),
                (-0.3821, 0.9225, 0.0212, 0.0512)),
    "untuck": ((-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50),
               (0.08, -1.0, 1.19, 1.94, -0.67, 1.03, 0.50),
               (0.5712, 0.1808, 0.2712), (0.5797, 0.1833, 0.1137), (0.5755, 0.1821, 0.1913),
               (0.1408, 0.9896, 0.0117, 0.0255)),
    "tuck": ((-1.0, -2.07, 3.0, 2.55, 0, 0.01, 0), (1.0, -2.07, -3.0, 2.55, 0, 0.01, 0),
             (-0.1254, 0.3574, 0.0864), (-0.1347, 0.3720, -0.0703), (-0.1301, 0.3648, 0.0069),
             (-0.9844, 0.1670, 0.0369, 0.0406)),
}
MIRROR_Y = np.array([1.0, -1.0, 1.0])
CLAW, VACUUM = 0.1577, 0.08


@pytest.fixture(scope="module")
def kin():
    k = {arm: ArmKinematics(arm) for arm in ("left", "right")}
    yield k
    for v in k.values():
        v.close()


def _mirror_quat(q):
    """The right arm mirrors the left through the x-z plane: (x, y, z, w) -> (-x, y, -z, w)."""
    return np.array([-q[0], q[1], -q[2], q[3]])


@pytest.mark.parametrize("name", sorted(VECTORS))
@pytest.mark.parametrize("arm", ["left", "right"])
def test_fk_matches_every_test_vector_within_1mm(kin, arm, name):
    ql, qr, hand, claw, vacuum, quat = VECTORS[name]
    q = ql if arm == "left" else qr
    sign = np.ones(3) if arm == "left" else MIRROR_Y
    hp, hq = kin[arm].link_pose(q, f"{arm}_hand")
    assert np.linalg.norm(hp - np.array(hand) * sign) < 1e-3
    want_q = np.array(quat) if arm == "left" else _mirror_quat(quat)
    want_q = want_q / np.linalg.norm(want_q)         # the doc rounds to 4 decimals
    assert quat_angle(hq, want_q) < 2e-3
    z = rotation_matrix(hq)[:, 2]
    # both tool variants on both arms: claw endpoint 0.1577, vacuum endpoint 0.08 along the hand z
    assert np.linalg.norm(hp + CLAW * z - np.array(claw) * sign) < 1e-3
    assert np.linalg.norm(hp + VACUUM * z - np.array(vacuum) * sign) < 1e-3
    # and the model's own tool frames: claw on the left, cup on the right
    tp, tq = kin[arm].fk(q)
    want_tool = (np.array(claw) if arm == "left" else np.array(vacuum)) * sign
    assert np.linalg.norm(tp - want_tool) < 1e-3
    assert quat_angle(tq, want_q) < 2e-3


def test_api_shape(kin):
    k = kin["left"]
    assert k.joint_names == ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1",
                             "left_w2"]
    assert kin["right"].tool_frame == "right_gripper" and k.tool_frame == "left_gripper"
    assert k.lower.shape == k.upper.shape == k.max_velocity.shape == (7,)
    assert k.upper[3] == pytest.approx(2.618) and k.max_velocity[6] == pytest.approx(4.0)


@pytest.mark.parametrize("arm", ["left", "right"])
def test_ik_round_trip_within_limits(kin, arm):
    k = kin[arm]
    rng = np.random.default_rng(7)
    solved = 0
    for _ in range(12):
        q = rng.uniform(k.lower * 0.6 + k.upper * 0.4 - 0.5, k.lower * 0.4 + k.upper * 0.6 + 0.5)
        q = np.clip(q, k.lower, k.upper)
        p, quat = k.fk(q)
        seed = np.clip(q + rng.normal(0, 0.3, 7), k.lower, k.upper)
        sol = k.ik(p, quat, seed=seed)
        assert np.all(sol >= k.lower) and np.all(sol <= k.upper)
        p2, q2 = k.fk(sol)
        assert np.linalg.norm(p2 - p) <= 0.002
        assert quat_angle(q2, quat) <= 0.02
        solved += 1
    assert solved == 12


def test_ik_of_the_cell_start_poses_points_the_gripper_down(kin):
    down = (0.0, 1.0, 0.0, 0.0)
    for arm, xyz in (("left", (0.602, 0.761, 0.107)), ("right", (0.666, -0.747, 0.180))):
        q = kin[arm].ik(xyz, down)
        p, quat = kin[arm].fk(q)
        assert np.linalg.norm(p - xyz) < 0.002 and quat_angle(quat, down) < 0.02


def test_ik_is_deterministic_for_a_seed(kin):
    k = kin["left"]
    target = k.fk([0.2, -0.6, 0.1, 1.2, -0.1, 0.9, 0.3])
    seed = [0.0, -0.5, 0.0, 1.0, 0.0, 1.0, 0.0]
    a = k.ik(*target, seed=seed)
    k.ik((0.5, 0.5, 0.0), (0, 1, 0, 0))              # something else in between
    b = k.ik(*target, seed=seed)
    assert np.array_equal(a, b)


def test_ik_refuses_an_unreachable_pose(kin):
    with pytest.raises(IKError, match="unreachable"):
        kin["left"].ik((2.5, 0.0, 0.3), (0, 1, 0, 0))


def test_ik_names_the_joint_limit_a_pose_would_break(kin):
    k = kin["left"]
    # stretched arm turned 143 deg at the shoulder: only s0 = 2.5 (limit 1.70) gets there
    p, quat = k.fk([2.5, 0, 0, 0, 0, 0, 0])
    with pytest.raises(IKError, match="left_s0"):
        k.ik(p, quat, seed=[1.7, 0, 0, 0, 0, 0, 0])


def test_bad_arguments_are_refused(kin):
    with pytest.raises(ValueError):
        ArmKinematics("middle")
    with pytest.raises(ValueError, match="joints"):
        kin["left"].fk([0, 0, 0])
    with pytest.raises(ValueError, match="orientation"):
        kin["left"].ik((0.6, 0.3, 0.0), (0, 0, 0, 0))
    with pytest.raises(ValueError, match="cannot load"):
        ArmKinematics("left", "/nonexistent/baxter.urdf")


def test_solve_batch_groups_keep_the_first_solving_start_and_stop_the_later_ones(kin):
    """Several starts per target in one batch, grouped by target (the reach analysis's second
    search): the first start, in order, that solves a target gives the same joints with groups
    as without, and the starts after it stop instead of iterating on."""
    k = kin["left"]
    rng = np.random.default_rng(3)
    mid = (k.lower + k.upper) / 2.0
    qs = mid + rng.uniform(-0.5, 0.5, (6, 7)) * (k.upper - k.lower) / 2.0
    R, p = k.chain.tool(qs)                       # targets the arm reaches
    starts = np.array(k.starts()[:4])
    n, m = len(qs), len(starts)
    P, Rs = np.tile(p, (m, 1)), np.tile(R, (m, 1, 1))
    S = np.repeat(starts, n, axis=0)              # start-major: item s * n + target
    groups = np.tile(np.arange(n), m)
    kw = dict(rotations=Rs, iterations=100, patience=6, min_gain=0.05)
    plain = k.solve_batch(P, None, S, **kw)
    grouped = k.solve_batch(P, None, S, groups=groups, **kw)

    def first(results):
        out = {}
        for i, r in enumerate(results):
            if groups[i] not in out and r.within(0.002, 0.02):
                out[groups[i]] = r.joints
        return out
    a, b = first(plain), first(grouped)
    assert len(a) >= n - 1 and sorted(a) == sorted(b)
    for g in a:
        np.testing.assert_array_equal(a[g], b[g])
    solved = [sum(r.within(0.002, 0.02) for r in res) for res in (plain, grouped)]
    assert solved[1] < solved[0]                  # later starts stopped before solving
    with pytest.raises(ValueError):
        k.solve_batch(P, None, S, groups=groups[:-1], **kw)

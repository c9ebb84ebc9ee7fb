//! Part 5 made concrete: the ROS 2 messages a LIDAR robot env's step corresponds to, with the
//! field names of `sensor_msgs/LaserScan`, `nav_msgs/Odometry` and `geometry_msgs/Twist`, in the
//! JSON form rosbridge uses (so `inf` ranges are `null`: JSON has no infinity).
//!
//! The frames are TurtleBot3's: the scan in `base_scan`, the pose of `base_link` in `odom`. Time is
//! the simulation's, `step · dt`, as a ROS node with `use_sim_time` would stamp it.

use serde::Serialize;
use serde_json::Value;

use crate::rl::env::{DT, MAX_ANGULAR, MAX_LINEAR};

/// The three topics of the module's `RoboROS2Env`, for one step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Messages {
    /// `/scan`, `sensor_msgs/msg/LaserScan`: what the policy observes.
    pub scan: Value,
    /// `/odom`, `nav_msgs/msg/Odometry`: where the robot is and how fast it moves.
    pub odom: Value,
    /// `/cmd_vel`, `geometry_msgs/msg/Twist`: the action, in m/s and rad/s; `None` before the first step.
    pub cmd_vel: Option<Value>,
}

/// The messages for a render state with a `lidar` (as `ObstacleAvoid-v0`'s) after `step` steps,
/// the last `action` (in [-1, 1], as the policy gives it) having been applied. `None` when the
/// state has no robot or no LIDAR.
pub fn messages(state: &Value, action: Option<&[f32]>, step: u32) -> Option<Messages> {
    let lidar = state.get("lidar")?;
    let (x, y, theta) = (num(state, "x")?, num(state, "y")?, num(state, "theta")?);
    let t = step as f64 * DT;
    let stamp = serde_json::json!({ "sec": t.floor() as i64, "nanosec": ((t - t.floor()) * 1e9).round() as i64 });
    let range_max = num(lidar, "range_max")?;
    let ranges: Vec<Value> = lidar
        .get("ranges")?
        .as_array()?
        .iter()
        .map(|r| match r.as_f64() {
            // Nothing within range: ROS drivers report +inf, which rosbridge writes as null.
            Some(r) if r < range_max => Value::from(r),
            _ => Value::Null,
        })
        .collect();
    let n = ranges.len() as f64;
    let angle_min = num(lidar, "angle_min")?;
    let increment = num(lidar, "angle_increment")?;
    let scan = serde_json::json!({
        "header": { "stamp": stamp, "frame_id": "base_scan" },
        "angle_min": angle_min,
        "angle_max": angle_min + increment * (n - 1.0),
        "angle_increment": increment,
        // The simulated LIDAR measures every ray at once.
        "time_increment": 0.0,
        "scan_time": DT,
        "range_min": num(lidar, "range_min")?,
        "range_max": range_max,
        "ranges": ranges,
        "intensities": [],
    });
    // The env's velocities are the commanded ones: one Euler step applies them exactly.
    let (v, w) = match action {
        Some([a0, a1, ..]) => (
            (*a0 as f64).clamp(-1.0, 1.0) * MAX_LINEAR,
            (*a1 as f64).clamp(-1.0, 1.0) * MAX_ANGULAR,
        ),
        _ => (0.0, 0.0),
    };
    let twist = |v: f64, w: f64| serde_json::json!({ "linear": { "x": v, "y": 0.0, "z": 0.0 }, "angular": { "x": 0.0, "y": 0.0, "z": w } });
    // The simulation knows its pose exactly; ROS drivers write zeros when they report no covariance.
    let unknown = vec![0.0f64; 36];
    let odom = serde_json::json!({
        "header": { "stamp": stamp, "frame_id": "odom" },
        "child_frame_id": "base_link",
        "pose": {
            "pose": {
                "position": { "x": x, "y": y, "z": 0.0 },
                // A rotation of theta about z, as a unit quaternion.
                "orientation": { "x": 0.0, "y": 0.0, "z": (theta / 2.0).sin(), "w": (theta / 2.0).cos() },
            },
            "covariance": unknown,
        },
        "twist": { "twist": twist(v, w), "covariance": unknown },
    });
    Some(Messages {
        scan,
        odom,
        cmd_vel: action.map(|_| twist(v, w)),
    })
}

fn num(v: &Value, key: &str) -> Option<f64> {
    v.get(key)?.as_f64()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::{make, MakeOptions};
    use crate::rl::space::Action;

    #[test]
    fn a_step_of_the_obstacle_robot_reads_as_scan_odom_and_cmd_vel() {
        let mut env = make("ObstacleAvoid-v0", &MakeOptions::default()).unwrap();
        env.reset(Some(3), None).unwrap();
        let action = [1.0f32, -0.5];
        env.step(Action::Box(&action)).unwrap();
        let state = env.render_state();
        let m = messages(&state, Some(&action), 1).unwrap();
        let ranges = m.scan["ranges"].as_array().unwrap();
        assert_eq!(ranges.len(), 16);
        let inc = m.scan["angle_increment"].as_f64().unwrap();
        assert!((m.scan["angle_max"].as_f64().unwrap() - (-std::f64::consts::PI + 15.0 * inc)).abs() < 1e-12);
        // Readings beyond range_max are null (inf), the others in [range_min, range_max).
        for r in ranges {
            if let Some(r) = r.as_f64() {
                assert!((0.1..5.0).contains(&r));
            }
        }
        assert_eq!(m.scan["header"]["stamp"]["nanosec"], 100_000_000);
        let cmd = m.cmd_vel.unwrap();
        assert_eq!(cmd["linear"]["x"], 0.5);
        assert_eq!(cmd["angular"]["z"], -0.5);
        assert_eq!(m.odom["twist"]["twist"], cmd);
        let q = &m.odom["pose"]["pose"]["orientation"];
        let theta = 2.0 * q["z"].as_f64().unwrap().atan2(q["w"].as_f64().unwrap());
        assert!((theta - state["theta"].as_f64().unwrap()).abs() < 1e-9);
        assert_eq!(m.odom["pose"]["pose"]["position"]["x"], state["x"]);
    }

    #[test]
    fn an_env_without_lidar_has_no_messages() {
        let mut env = make("ReachGoal-v1", &MakeOptions::default()).unwrap();
        env.reset(Some(0), None).unwrap();
        assert!(messages(&env.render_state(), None, 0).is_none());
    }
}

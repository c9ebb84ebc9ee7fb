//! [`HookEnv`]: a built-in robot whose observation, reward and termination a script defines.
//!
//! The robot, its start, goal, obstacles and LIDAR are the native env's, drawn from the same RNG
//! stream, so the same reset seed gives the same episode as `ReachGoal-v0`/`-v1` (or
//! `ObstacleAvoid-v0`): curves of different rewards compare on equal terms.
//!
//! `state` (and `next_state`) is a read-only record:
//!
//! | field | meaning |
//! |-------|---------|
//! | `x`, `y`, `theta` | the robot's pose (m, m, rad in [-π, π]) |
//! | `goal_x`, `goal_y` | the goal (m) |
//! | `distance` | from the robot to the goal (m) |
//! | `reached` | `distance < 0.3` m (`goal_radius`) |
//! | `out_of_arena` | `|x|` or `|y|` > 10 m (`arena`) |
//! | `steps` | steps taken in this episode |
//! | `ranges`, `nearness` | ObstacleAvoid only: the LIDAR's ranges (m) and `min(1, 0.5/(r+0.1))` |
//! | `collision` | ObstacleAvoid only: the robot touched an obstacle or a wall on this step |
//!
//! `action` is the action as the policy gave it, a 2-element array (`a0` linear, `a1` angular,
//! clipped to [-1, 1] by the robot).

use std::sync::Arc;

use serde_json::Value as Json;

use super::owned::Owned;
use super::program::Program;
use super::session::{Arg, Session};
use super::{Limits, Location};
use crate::rl::env::layout::{self, EnvLayout};
use crate::rl::env::obstacle_avoid::nearness;
use crate::rl::env::reach_goal::{ARENA, GOAL_RADIUS};
use crate::rl::env::{Env, EnvError, Info, ObstacleAvoid, ReachGoalV0, Transition};
use crate::rl::space::{Action, Space};

/// Which built-in robot a hook script drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotBase {
    ReachGoal,
    ObstacleAvoid,
}

enum Robot {
    Reach(ReachGoalV0),
    Obstacle(ObstacleAvoid),
}

impl Robot {
    fn env(&mut self) -> &mut dyn Env {
        match self {
            Robot::Reach(e) => e,
            Robot::Obstacle(e) => e,
        }
    }
    fn env_ref(&self) -> &dyn Env {
        match self {
            Robot::Reach(e) => e,
            Robot::Obstacle(e) => e,
        }
    }

    /// The record a script sees, after `steps` steps (and the step's collision flag).
    fn state(&self, steps: u32, collision: bool) -> Record {
        let (pose, goal) = match self {
            Robot::Reach(e) => e.state(),
            Robot::Obstacle(e) => e.state(),
        }
        .expect("state is read after a reset");
        let d = pose.distance_to(goal);
        let mut fields = vec![
            ("x", Owned::Float(pose.x)),
            ("y", Owned::Float(pose.y)),
            ("theta", Owned::Float(pose.theta)),
            ("goal_x", Owned::Float(goal[0])),
            ("goal_y", Owned::Float(goal[1])),
            ("distance", Owned::Float(d)),
            ("reached", Owned::Bool(d < GOAL_RADIUS)),
            (
                "out_of_arena",
                Owned::Bool(pose.x.abs() > ARENA || pose.y.abs() > ARENA),
            ),
            ("steps", Owned::Int(steps as i32)),
            ("goal_radius", Owned::Float(GOAL_RADIUS)),
            ("arena", Owned::Float(ARENA)),
        ];
        if let Robot::Obstacle(e) = self {
            let ranges = e.ranges().to_vec();
            fields.push(("nearness", Owned::Array(ranges.iter().map(|r| nearness(*r)).collect())));
            fields.push(("ranges", Owned::Array(ranges)));
            fields.push(("collision", Owned::Bool(collision)));
        }
        fields
    }
}

/// A built-in robot with a script's observation, reward and termination.
pub struct HookEnv {
    program: Arc<Program>,
    robot: Robot,
    session: Session,
    observation_space: Space,
    /// The native env's own observation, written and discarded.
    scratch: Vec<f32>,
    /// The record of the robot now (`None` before the first reset).
    state: Option<Record>,
    steps: u32,
    /// Whether the script's `terminated` ended the episode where the native rule would not.
    ended_by_script: bool,
}

/// What `state` holds for a script.
type Record = Vec<(&'static str, Owned)>;

impl HookEnv {
    pub fn new(program: Arc<Program>, base: RobotBase, limits: Limits) -> HookEnv {
        let robot = match base {
            RobotBase::ReachGoal => Robot::Reach(ReachGoalV0::new()),
            RobotBase::ObstacleAvoid => Robot::Obstacle(ObstacleAvoid::default()),
        };
        let scratch = vec![0.0; robot.env_ref().observation_space().flat_dim()];
        let observation_space = program
            .top_level_spaces()
            .0
            .cloned()
            .expect("a hook program has an observation space");
        HookEnv {
            session: Session::new(program.clone(), limits),
            program,
            robot,
            observation_space,
            scratch,
            state: None,
            steps: 0,
            ended_by_script: false,
        }
    }

    fn call(&mut self, function: &'static str, args: Vec<Arg>) -> Result<Owned, EnvError> {
        self.session.call(function, args, vec![]).map_err(EnvError::Script)
    }

    /// Writes the script's observation of `state` and keeps `state` as the robot's now.
    fn observe(&mut self, state: Record, obs: &mut [f32]) -> Result<(), EnvError> {
        let out = self.call("observation", vec![Arg::Record(state.clone())])?;
        self.state = Some(state);
        self.program.observation("observation", &out, obs)
    }
}

impl Env for HookEnv {
    fn id(&self) -> &str {
        self.program.env_id()
    }
    fn observation_space(&self) -> &Space {
        &self.observation_space
    }
    fn action_space(&self) -> &Space {
        self.robot.env_ref().action_space()
    }

    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Json>, obs: &mut [f32]) -> Result<Info, EnvError> {
        let info = self.robot.env().reset_into(seed, options, &mut self.scratch)?;
        self.steps = 0;
        self.ended_by_script = false;
        self.observe(self.robot.state(0, false), obs)?;
        Ok(info)
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        let before = self
            .state
            .take()
            .ok_or_else(|| EnvError::NotReset(self.id().to_string()))?;
        let native = self.robot.env().step_into(action, &mut self.scratch)?;
        self.steps += 1;
        let after = self.robot.state(self.steps, native.info.collision.unwrap_or(false));
        let action_arg = match action {
            Action::Box(a) => Owned::Array(a.iter().map(|x| *x as f64).collect()),
            Action::Discrete(a) => Owned::Int(a as i32),
        };
        let reward = self.call(
            "reward",
            vec![Arg::Record(before), Arg::Value(action_arg), Arg::Record(after.clone())],
        )?;
        let reward = self.program.reward("reward", &reward)?;
        let terminated = if self.program.defines("terminated") {
            match self.call("terminated", vec![Arg::Record(after.clone())])? {
                Owned::Bool(b) => b,
                _ => {
                    return Err(EnvError::Script(
                        self.program
                            .result_error("terminated", "precisa devolver True ou False"),
                    ))
                }
            }
        } else {
            native.terminated
        };
        self.ended_by_script = terminated && !native.terminated;
        self.observe(after, obs)?;
        Ok(Transition {
            reward,
            terminated,
            truncated: false,
            info: native.info,
        })
    }

    fn render_state(&self) -> Json {
        self.robot.env_ref().render_state()
    }

    fn layout(&self) -> EnvLayout {
        let mut l = self.robot.env_ref().layout();
        l.observation = layout::generic(&self.observation_space, self.action_space()).observation;
        l
    }

    fn end_reason(&self) -> Option<String> {
        if self.ended_by_script {
            Some("o seu terminated(state) devolveu True".into())
        } else {
            self.robot.env_ref().end_reason()
        }
    }

    fn prints(&self) -> Vec<String> {
        self.session.prints()
    }

    fn observation_source(&self, _call: &str) -> Option<Location> {
        self.program.return_location("observation")
    }
}

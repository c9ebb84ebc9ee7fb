//! What the server keeps of each job as it trains: its newest checkpoints plus a few milestones
//! (to resume from, and to show how the policy improved), and its newest evaluations.
//! Everything else is deleted as new ones come, so a job's share of the disk is bounded.

/// How much of each job is kept. All configurable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Retention {
    /// The newest checkpoints kept (a resume starts from the newest).
    pub checkpoints_keep_last: usize,
    /// Checkpoints kept at evenly spaced fractions of a run: with 4, the first at or past 25 %, 50 %
    /// and 75 % of `total_timesteps` (100 % is the model).
    pub checkpoint_milestones: u64,
    /// Evaluations kept per job, the newest (the final one is always kept).
    pub evaluations_per_job: usize,
}

impl Default for Retention {
    fn default() -> Self {
        Retention {
            checkpoints_keep_last: 3,
            checkpoint_milestones: 4,
            evaluations_per_job: 20,
        }
    }
}

impl Retention {
    /// Which of a job's checkpoints to delete: `steps` are their step counts, ascending, of a run
    /// of `total` steps. Returns indices into `steps`.
    pub fn checkpoints_to_delete(&self, steps: &[u64], total: u64) -> Vec<usize> {
        let newest = steps.len().saturating_sub(self.checkpoints_keep_last);
        let milestones: Vec<usize> = (1..self.checkpoint_milestones)
            .filter_map(|m| {
                let at = total.saturating_mul(m) / self.checkpoint_milestones;
                steps.iter().position(|&s| s >= at)
            })
            .collect();
        (0..newest).filter(|i| !milestones.contains(i)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_newest_and_the_milestones() {
        let r = Retention::default();
        // A 1M-step run checkpointed every 100k steps.
        let steps: Vec<u64> = (1..=10).map(|k| k * 100_000).collect();
        let gone = r.checkpoints_to_delete(&steps, 1_000_000);
        let kept: Vec<u64> = (0..steps.len())
            .filter(|i| !gone.contains(i))
            .map(|i| steps[i])
            .collect();
        assert_eq!(kept, [300_000, 500_000, 800_000, 900_000, 1_000_000]);
        // A 250k milestone falls between checkpoints: the first one past it stands for it.
        assert!(kept.contains(&300_000));
        assert!(
            r.checkpoints_to_delete(&steps[..3], 1_000_000).is_empty(),
            "few enough: all kept"
        );
        let none = Retention {
            checkpoints_keep_last: 1,
            checkpoint_milestones: 1,
            ..Default::default()
        };
        assert_eq!(
            none.checkpoints_to_delete(&steps, 1_000_000),
            (0..9).collect::<Vec<_>>()
        );
    }
}

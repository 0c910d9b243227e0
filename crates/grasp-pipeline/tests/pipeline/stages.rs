//! The threaded stage machinery on toy integer stages: results, failures and panics at
//! every position (named, never hung), cancellation from outside, the two recon ⇄ planner
//! feed modes, and the timings. Every run goes through a 10 s watchdog.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use grasp_pipeline::{
    Cancellation, FeedMode, FeedPoll, FeedStats, PipelineError, RunInfo, Stage, StageRunner,
    snapshot_link, stage_channel,
};

/// Runs `f` on its own thread and fails the test if it does not return within 10 s.
fn within_10_s<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(10)) {
        Ok(v) => v,
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("{what}: no result within 10 s (hung)"),
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("{what}: the run itself panicked"),
    }
}

const N: u64 = 50;
const LOCK_STEP: FeedMode = FeedMode::LockStep { capacity: 2 };

/// What to break in the toy pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fault {
    None,
    Fail(Stage),
    Panic(Stage),
}

impl Fault {
    /// Breaks `stage` here if it is the one.
    fn strike(self, stage: Stage) -> Result<(), PipelineError> {
        match self {
            Fault::Fail(s) if s == stage => Err(PipelineError::Usage {
                message: "injected failure".into(),
            }),
            Fault::Panic(s) if s == stage => panic!("injected panic in {stage}"),
            _ => Ok(()),
        }
    }
}

fn early_end(what: &str) -> PipelineError {
    PipelineError::Usage {
        message: format!("{what} ended early"),
    }
}

/// vision (1..=N) → preshape (squares) → recon (running sums, published as snapshots) ⇄
/// plan (every snapshot it sees) → trajectories (the plan). Every stage is strict: an
/// input that ends early is an error of its own, which must never mask the real cause.
/// The fault strikes after 10 items (plan: on the first snapshot from the 10th on;
/// trajectories: on its one item).
fn toy_pipeline(
    mode: FeedMode,
    fault: Fault,
) -> Result<(Vec<u64>, FeedStats, RunInfo), PipelineError> {
    let runner = StageRunner::new();
    let (to_preshape, from_vision) = stage_channel::<u64>(4);
    let (to_recon, from_preshape) = stage_channel::<u64>(4);
    let (publisher, feed) = snapshot_link::<Arc<u64>>(mode, runner.cancellation());
    let (to_trajectories, from_plan) = stage_channel::<Vec<u64>>(1);
    let mut result = None;
    let mut stats = FeedStats::default();
    let (result_ref, stats_ref) = (&mut result, &mut stats);
    let info = runner
        .stage_with(Stage::Vision, to_preshape, move |ctx, tx| {
            for i in 1..=N {
                if i == 10 {
                    fault.strike(ctx.stage())?;
                }
                ctx.send(tx, i)?;
            }
            Ok(())
        })
        .stage_with(
            Stage::Preshape,
            (from_vision, to_recon),
            move |ctx, (rx, tx)| {
                let mut n = 0;
                while let Some(x) = ctx.recv(rx)? {
                    n += 1;
                    if n == 10 {
                        fault.strike(ctx.stage())?;
                    }
                    ctx.send(tx, x * x)?;
                }
                if n == N {
                    Ok(())
                } else {
                    Err(early_end("vision"))
                }
            },
        )
        .stage_with(
            Stage::Recon,
            (from_preshape, publisher),
            move |ctx, (rx, publisher)| {
                let mut sum = 0;
                while let Some(y) = ctx.recv(rx)? {
                    sum += y;
                    publisher.publish(Arc::new(sum))?;
                    if publisher.published() == 10 {
                        fault.strike(ctx.stage())?;
                    }
                }
                if publisher.published() == N {
                    Ok(())
                } else {
                    Err(early_end("preshape"))
                }
            },
        )
        .stage_with(
            Stage::Plan,
            (feed, to_trajectories),
            move |ctx, (feed, tx)| {
                let mut seen = Vec::new();
                while let Some(snapshot) = feed.recv()? {
                    ctx.start_work();
                    seen.push(*snapshot);
                    // Free-running may skip the 10th snapshot, never the last.
                    if feed.stats().last_sequence >= 10 {
                        fault.strike(ctx.stage())?;
                    }
                }
                *stats_ref = feed.stats();
                if seen.last() != Some(&(N * (N + 1) * (2 * N + 1) / 6)) {
                    return Err(early_end("the surface stream"));
                }
                ctx.send(tx, seen)
            },
        )
        .stage_with(Stage::Trajectories, from_plan, move |ctx, rx| {
            let plan = ctx.recv(rx)?.ok_or_else(|| early_end("the plan"))?;
            fault.strike(ctx.stage())?;
            *result_ref = Some(plan);
            Ok(())
        })
        .run()?;
    Ok((result.expect("trajectories stored the plan"), stats, info))
}

fn partial_sums_of_squares() -> Vec<u64> {
    (1..=N)
        .scan(0, |s, i| {
            *s += i * i;
            Some(*s)
        })
        .collect()
}

const TOY_STAGES: [Stage; 5] = [
    Stage::Vision,
    Stage::Preshape,
    Stage::Recon,
    Stage::Plan,
    Stage::Trajectories,
];

#[test]
fn stage_names_are_the_report_names() {
    let names: Vec<String> = Stage::ALL.iter().map(Stage::to_string).collect();
    assert_eq!(
        names,
        [
            "vision",
            "preshape",
            "recon",
            "plan",
            "trajectories",
            "clik"
        ]
    );
    for s in Stage::ALL {
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(json, format!("\"{s}\""));
        assert_eq!(serde_json::from_str::<Stage>(&json).unwrap(), s);
    }
}

#[test]
fn a_five_stage_toy_pipeline_computes_the_right_result() {
    let expected = partial_sums_of_squares();
    assert_eq!(*expected.last().unwrap(), 42_925);

    let (plan, stats, info) = within_10_s("lock-step", || {
        toy_pipeline(LOCK_STEP, Fault::None).unwrap()
    });
    assert_eq!(plan, expected, "lock-step: the planner sees every snapshot");
    assert_eq!(
        stats,
        FeedStats {
            received: N,
            skipped: 0,
            last_sequence: N
        }
    );
    let ran: Vec<Stage> = info.spans.iter().map(|s| s.stage).collect();
    assert_eq!(ran, TOY_STAGES);

    let (plan, stats, _) = within_10_s("free-running", || {
        toy_pipeline(FeedMode::FreeRunning, Fault::None).unwrap()
    });
    assert_eq!(
        plan.last(),
        expected.last(),
        "the last snapshot is never skipped"
    );
    assert!(plan.windows(2).all(|w| w[0] < w[1]), "in order: {plan:?}");
    assert!(plan.iter().all(|v| expected.contains(v)));
    assert_eq!(stats.received, plan.len() as u64);
    assert_eq!(stats.received + stats.skipped, N);
}

#[test]
fn a_failing_stage_is_reported_by_name_at_every_position() {
    for mode in [LOCK_STEP, FeedMode::FreeRunning] {
        for stage in TOY_STAGES {
            let err = within_10_s(&format!("{stage} fails"), move || {
                toy_pipeline(mode, Fault::Fail(stage)).unwrap_err()
            });
            assert_eq!(err.to_string(), format!("{stage} stage: injected failure"));
            match err {
                PipelineError::Stage { stage: s, source } => {
                    assert_eq!(s, stage);
                    assert!(matches!(*source, PipelineError::Usage { .. }), "{source:?}");
                }
                other => panic!("{stage}: expected a stage error, got {other:?}"),
            }
        }
    }
}

#[test]
fn a_panicking_stage_is_reported_with_its_message_at_every_position() {
    for stage in TOY_STAGES {
        let err = within_10_s(&format!("{stage} panics"), move || {
            toy_pipeline(LOCK_STEP, Fault::Panic(stage)).unwrap_err()
        });
        match err {
            PipelineError::StagePanicked { stage: s, message } => {
                assert_eq!(s, stage);
                assert_eq!(message, format!("injected panic in {stage}"));
            }
            other => panic!("{stage}: expected a panic report, got {other:?}"),
        }
    }
}

#[test]
fn cancellation_from_outside_stops_long_and_blocked_stages() {
    let (err, elapsed) = within_10_s("cancelled run", || {
        let token = Cancellation::new();
        let remote = token.clone();
        let canceller = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            remote.cancel();
        });
        let (tx, rx) = stage_channel::<u64>(1);
        let (publisher, feed) = snapshot_link::<u64>(LOCK_STEP, &token);
        let start = Instant::now();
        let result = StageRunner::with_cancellation(token)
            // Blocks on a full channel: preshape never reads.
            .stage_with(Stage::Vision, tx, |ctx, tx| {
                loop {
                    ctx.send(tx, 1)?;
                }
            })
            // Sleeps for an hour.
            .stage_with(Stage::Preshape, rx, |ctx, _rx| {
                ctx.sleep(Duration::from_secs(3600))
            })
            // Computes forever, polling the token.
            .stage_with(Stage::Recon, publisher, |ctx, _publisher| {
                let mut x = 1_u64;
                while !ctx.is_cancelled() {
                    x = std::hint::black_box(x.wrapping_mul(6_364_136_223_846_793_005));
                }
                ctx.check()
            })
            // Waits on a feed that never gets a snapshot.
            .stage_with(Stage::Plan, feed, |_ctx, feed| feed.recv().map(|_| ()))
            .run();
        canceller.join().unwrap();
        (result.unwrap_err(), start.elapsed())
    });
    assert!(matches!(err, PipelineError::Cancelled), "{err:?}");
    assert!(elapsed >= Duration::from_millis(50), "{elapsed:?}");
    assert!(elapsed < Duration::from_secs(5), "{elapsed:?}");
}

/// Recon publishes `count` snapshots of a growing vector; a slow planner folds every one
/// it sees. Returns the fold, the sequence numbers seen, the feed's stats and the largest
/// lead the producer had on the consumer.
fn recon_and_plan(
    mode: FeedMode,
    count: u64,
    consumer_delay: Duration,
) -> (u64, Vec<u64>, FeedStats, u64) {
    let runner = StageRunner::new();
    let (publisher, feed) = snapshot_link::<Arc<Vec<u64>>>(mode, runner.cancellation());
    let published = AtomicU64::new(0);
    let published = &published;
    let mut out = (0, Vec::new(), FeedStats::default(), 0);
    let out_ref = &mut out;
    runner
        .stage_with(Stage::Recon, publisher, move |_ctx, publisher| {
            let mut grid = Vec::new();
            for step in 1..=count {
                grid.push(step * step % 97);
                publisher.publish(Arc::new(grid.clone()))?;
                published.store(publisher.published(), Ordering::SeqCst);
            }
            Ok(())
        })
        .stage_with(Stage::Plan, feed, move |ctx, feed| {
            let (mut fold, mut seen, mut lead) = (17_u64, Vec::new(), 0);
            while let Some(snapshot) = feed.next() {
                let sequence = feed.stats().last_sequence;
                lead = lead.max(published.load(Ordering::SeqCst).saturating_sub(sequence));
                seen.push(snapshot.len() as u64);
                for v in snapshot.iter() {
                    fold = fold.wrapping_mul(1_000_003).wrapping_add(*v);
                }
                std::thread::sleep(consumer_delay);
            }
            ctx.check()?;
            *out_ref = (fold, seen, feed.stats(), lead);
            Ok(())
        })
        .run()
        .unwrap();
    out
}

#[test]
fn lock_step_delivers_every_snapshot_in_order_and_is_deterministic() {
    let mut folds = Vec::new();
    for run in 0..5 {
        let (fold, seen, stats, lead) = within_10_s("lock-step", || {
            recon_and_plan(LOCK_STEP, 200, Duration::from_micros(100))
        });
        assert_eq!(seen, (1..=200).collect::<Vec<u64>>(), "run {run}");
        assert_eq!(stats.received, 200);
        assert_eq!(stats.skipped, 0);
        // The producer blocks: at most `capacity` snapshots wait unread, plus the one it
        // may finish publishing as the consumer takes one.
        assert!(
            lead <= 2 + 1,
            "run {run}: the producer ran {lead} snapshots ahead"
        );
        folds.push(fold);
    }
    assert!(folds.iter().all(|&f| f == folds[0]), "{folds:?}");
}

#[test]
fn free_running_never_blocks_the_producer_and_delivers_the_newest() {
    // Nobody reads while 200 snapshots are published: a blocking producer would hang here.
    let (skipped, first, after) = within_10_s("unread free-running feed", || {
        let token = Cancellation::new();
        let (mut publisher, mut feed) = snapshot_link::<u64>(FeedMode::FreeRunning, &token);
        for step in 1..=200 {
            publisher.publish(step).unwrap();
        }
        publisher.finish();
        let first = feed.next();
        let after = feed.next();
        (feed.stats().skipped, first, after)
    });
    assert_eq!(first, Some(200));
    assert_eq!(after, None);
    assert_eq!(skipped, 199);

    // Threaded: a slow consumer sees increasing sequence numbers ending with the last.
    let (_, seen, stats, _) = within_10_s("free-running", || {
        recon_and_plan(FeedMode::FreeRunning, 200, Duration::from_millis(1))
    });
    assert!(
        seen.windows(2).all(|w| w[0] < w[1]),
        "out of order: {seen:?}"
    );
    assert_eq!(
        seen.last(),
        Some(&200),
        "the last snapshot is never skipped"
    );
    assert_eq!(stats.received, seen.len() as u64);
    assert_eq!(stats.received + stats.skipped, 200);
}

#[test]
fn try_recv_tells_pending_ready_and_finished() {
    for mode in [LOCK_STEP, FeedMode::FreeRunning] {
        let token = Cancellation::new();
        let (mut publisher, mut feed) = snapshot_link::<u32>(mode, &token);
        assert_eq!(feed.try_recv().unwrap(), FeedPoll::Pending, "{mode:?}");
        publisher.publish(7).unwrap();
        assert_eq!(feed.try_recv().unwrap(), FeedPoll::Ready(7), "{mode:?}");
        assert_eq!(feed.try_recv().unwrap(), FeedPoll::Pending, "{mode:?}");
        publisher.publish(8).unwrap();
        drop(publisher);
        assert_eq!(feed.try_recv().unwrap(), FeedPoll::Ready(8), "{mode:?}");
        assert_eq!(feed.try_recv().unwrap(), FeedPoll::Finished, "{mode:?}");
        assert_eq!(feed.recv().unwrap(), None, "{mode:?}");
        token.cancel();
        assert!(matches!(feed.try_recv(), Err(PipelineError::Cancelled)));
        assert!(matches!(feed.recv(), Err(PipelineError::Cancelled)));
    }
    // A publisher whose feed is gone hears about it.
    for mode in [LOCK_STEP, FeedMode::FreeRunning] {
        let token = Cancellation::new();
        let (mut publisher, feed) = snapshot_link::<u32>(mode, &token);
        drop(feed);
        assert!(matches!(
            publisher.publish(1),
            Err(PipelineError::Disconnected)
        ));
    }
}

#[test]
fn timings_are_non_negative_and_the_total_covers_every_stage() {
    let (_, _, info) = within_10_s("timings", || toy_pipeline(LOCK_STEP, Fault::None).unwrap());
    let t = &info.timings;
    for stage in TOY_STAGES {
        let ms = t
            .get(stage)
            .unwrap_or_else(|| panic!("{stage} has no time"));
        assert!(ms >= 0.0, "{stage}: {ms}");
        assert!(t.total >= ms, "{stage}: {ms} > total {}", t.total);
    }
    assert_eq!(t.clik, None);
    assert!(t.total >= t.max_stage());
    for s in &info.spans {
        assert!(0.0 <= s.start_ms, "{s:?}");
        assert!(
            s.start_ms <= s.work_start_ms && s.work_start_ms <= s.end_ms,
            "{s:?}"
        );
        assert!(s.end_ms <= t.total, "{s:?} ends after the run");
        assert_eq!(t.get(s.stage), Some(s.work_ms()));
    }
    let json = serde_json::to_value(t).unwrap();
    let mut keys: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "plan",
            "preshape",
            "recon",
            "total",
            "trajectories",
            "vision"
        ]
    );

    // A stage that sleeps 30 ms is timed at ≥ 30 ms, and the run at least as long.
    let info = within_10_s("sleeping stage", || {
        StageRunner::new()
            .stage(Stage::Recon, |_| {
                std::thread::sleep(Duration::from_millis(30));
                Ok(())
            })
            .stage(Stage::Plan, |_| Ok(()))
            .run()
            .unwrap()
    });
    let recon = info.timings.recon.unwrap();
    assert!(recon >= 30.0, "{recon}");
    assert!(info.timings.total >= recon);
    assert!(info.timings.plan.unwrap() < recon);
    assert_eq!(info.timings.vision, None);

    // The wait for the first input is not a stage's work: preshape waits 100 ms for
    // vision, then works 10 ms.
    let info = within_10_s("waiting stage", || {
        let (tx, rx) = stage_channel::<u32>(1);
        StageRunner::new()
            .stage_with(Stage::Vision, tx, |ctx, tx| {
                ctx.sleep(Duration::from_millis(100))?;
                ctx.send(tx, 1)
            })
            .stage_with(Stage::Preshape, rx, |ctx, rx| {
                while ctx.recv(rx)?.is_some() {
                    ctx.sleep(Duration::from_millis(10))?;
                }
                Ok(())
            })
            .run()
            .unwrap()
    });
    let [vision, preshape] = [info.spans[0], info.spans[1]];
    assert_eq!(preshape.stage, Stage::Preshape);
    assert!(
        preshape.work_start_ms >= vision.start_ms + 100.0,
        "{preshape:?}"
    );
    assert!(preshape.work_ms() >= 10.0, "{preshape:?}");
    assert!(
        preshape.work_ms() < 100.0,
        "the wait is counted: {preshape:?}"
    );
    assert!(info.timings.vision.unwrap() >= 100.0);
    assert!(info.timings.total >= 110.0);
}

#[test]
fn invalid_pipelines_are_rejected() {
    assert!(matches!(
        StageRunner::new().run(),
        Err(PipelineError::InvalidPipeline { .. })
    ));
    let err = StageRunner::new()
        .stage(Stage::Plan, |_| Ok(()))
        .stage(Stage::Plan, |_| Ok(()))
        .run()
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid pipeline: stage `plan` added twice"
    );
}

#[test]
fn a_stage_whose_downstream_hangs_up_early_is_reported_as_disconnected() {
    let err = within_10_s("hang-up", || {
        let (tx, rx) = stage_channel::<u64>(1);
        StageRunner::new()
            .stage_with(Stage::Vision, tx, |ctx, tx| {
                loop {
                    ctx.send(tx, 1)?;
                }
            })
            .stage_with(Stage::Preshape, rx, |ctx, rx| ctx.recv(rx).map(|_| ()))
            .run()
            .unwrap_err()
    });
    match err {
        PipelineError::Stage { stage, source } => {
            assert_eq!(stage, Stage::Vision);
            assert!(matches!(*source, PipelineError::Disconnected), "{source:?}");
        }
        other => panic!("expected vision: disconnected, got {other:?}"),
    }
}

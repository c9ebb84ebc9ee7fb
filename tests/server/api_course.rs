//! The API behind the lessons' interactive pieces, against the real server: env sessions (the
//! stepper and the ROS 2 view), the env checker's reports, policies compared on the same seeds,
//! and a student's progress through the course.

use crate::common;

use common::{small, spawn};
use serde_json::{json, Value};

#[tokio::test(flavor = "multi_thread")]
async fn a_session_is_stepped_by_hand_and_by_a_policy() {
    let app = spawn(1, None).await;
    let (s, v) = app
        .post("/api/envs/ReachGoal-v1/sessions", json!({"seed": 7}), "ana")
        .await;
    assert_eq!(s, 201, "{v}");
    let id = v["id"].as_u64().unwrap();
    assert_eq!((v["step"].as_u64(), v["seed"].as_u64()), (Some(0), Some(7)));
    assert!(v["reward"].is_null() && v["action"].is_null());
    assert!(v["state"]["goal"].is_array(), "{v}");

    // The student drives: rewards add up to the return, the state moves.
    let mut total = 0.0;
    let mut last = v.clone();
    for action in [[1.0, 0.0], [1.0, 0.5], [0.0, -1.0]] {
        let (s, step) = app
            .post(&format!("/api/sessions/{id}/step"), json!({ "action": action }), "ana")
            .await;
        assert_eq!(s, 200, "{step}");
        total += step["reward"].as_f64().unwrap();
        assert_eq!(step["action"], json!(action));
        last = step;
    }
    assert_eq!(last["step"], 3);
    assert!((last["return"].as_f64().unwrap() - total).abs() < 1e-9);
    assert_ne!(last["state"]["x"], v["state"]["x"]);

    // Wrong actions and wrong requests say what is allowed.
    for (body, code) in [
        (json!({"action": [1.0]}), "invalid_action"),
        (json!({"action": 1}), "invalid_action"),
        (json!({"policy": "reactive"}), "unknown_policy"),
        (json!({"policy": "trained"}), "invalid_step"),
        (json!({}), "invalid_step"),
        (json!({"action": [0, 0], "policy": "random"}), "invalid_step"),
    ] {
        let (s, e) = app.post(&format!("/api/sessions/{id}/step"), body.clone(), "ana").await;
        assert_eq!(e["error"]["code"], code, "{body} → {s} {e}");
    }

    // The proportional controller drives toward the goal; then the episode is over until a reset.
    let mut step = last;
    while !(step["terminated"].as_bool().unwrap() || step["truncated"].as_bool().unwrap()) {
        step = app
            .post(
                &format!("/api/sessions/{id}/step"),
                json!({"policy": "proportional"}),
                "ana",
            )
            .await
            .1;
    }
    assert!(
        step["info"]["is_success"] == true
            || step["info"]["distance"].as_f64().unwrap() < v["info"]["distance"].as_f64().unwrap() / 2.0,
        "{step}"
    );
    let (s, e) = app
        .post(&format!("/api/sessions/{id}/step"), json!({"action": [0, 0]}), "ana")
        .await;
    assert_eq!((s, e["error"]["code"].as_str()), (409, Some("episode_over")));
    let (s, again) = app
        .post(&format!("/api/sessions/{id}/reset"), json!({"seed": 7}), "ana")
        .await;
    assert_eq!(s, 200);
    assert_eq!(again["observation"], v["observation"], "the same seed, the same start");
    let (_, next) = app.post(&format!("/api/sessions/{id}/reset"), json!({}), "ana").await;
    assert_eq!(next["seed"], 8, "no seed: the next one");

    assert_eq!(app.delete_as(&format!("/api/sessions/{id}"), "ana").await, 204);
    let (s, e) = app.post(&format!("/api/sessions/{id}/reset"), json!({}), "ana").await;
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("session_not_found")));
    let (s, e) = app.post("/api/envs/Pendulum-v1/sessions", json!({}), "ana").await;
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("unknown_env")), "{e}");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_trained_job_drives_a_session_and_the_ros2_view_carries_real_message_fields() {
    let app = spawn(1, None).await;
    let job = app.create(small(2048), "ana").await;
    app.wait_status(job, &["finished"]).await;
    let (_, v) = app
        .post("/api/envs/CartPole-v1/sessions", json!({"seed": 1}), "ana")
        .await;
    let id = v["id"].as_u64().unwrap();
    let (s, step) = app
        .post(
            &format!("/api/sessions/{id}/step"),
            json!({"policy": "trained", "job": job}),
            "ana",
        )
        .await;
    assert_eq!(s, 200, "{step}");
    assert!(step["action"].as_u64().unwrap() < 2);
    let (_, robot) = app.post("/api/envs/ObstacleAvoid-v0/sessions", json!({}), "ana").await;
    let rid = robot["id"].as_u64().unwrap();
    let (s, e) = app
        .post(
            &format!("/api/sessions/{rid}/step"),
            json!({"policy": "trained", "job": job}),
            "ana",
        )
        .await;
    assert_eq!((s, e["error"]["code"].as_str()), (422, Some("env_mismatch")), "{e}");

    let (_, ros) = app
        .post(
            "/api/envs/ObstacleAvoid-v0/sessions",
            json!({"seed": 2, "ros2": true}),
            "ana",
        )
        .await;
    assert!(
        ros["ros2"]["cmd_vel"].is_null(),
        "nothing commanded before the first step"
    );
    let rid = ros["id"].as_u64().unwrap();
    let (_, step) = app
        .post(
            &format!("/api/sessions/{rid}/step"),
            json!({"policy": "potential"}),
            "ana",
        )
        .await;
    let m = &step["ros2"];
    for key in [
        "angle_min",
        "angle_max",
        "angle_increment",
        "time_increment",
        "scan_time",
        "range_min",
        "range_max",
        "ranges",
        "intensities",
    ] {
        assert!(m["scan"].get(key).is_some(), "LaserScan.{key}: {m}");
    }
    assert_eq!(m["scan"]["ranges"].as_array().unwrap().len(), 16);
    assert_eq!(m["odom"]["child_frame_id"], "base_link");
    assert_eq!(m["odom"]["pose"]["pose"]["position"]["x"], step["state"]["x"]);
    let v_cmd = m["cmd_vel"]["linear"]["x"].as_f64().unwrap();
    let a0 = step["action"][0].as_f64().unwrap().clamp(-1.0, 1.0);
    assert!((v_cmd - 0.5 * a0).abs() < 1e-6, "Twist.linear.x is 0.5 m/s × a0");
    let (_, plain) = app.post("/api/envs/ObstacleAvoid-v0/sessions", json!({}), "ana").await;
    assert!(plain.get("ros2").is_none(), "only when asked for");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_checker_reports_every_env() {
    let app = spawn(1, None).await;
    for id in ["CartPole-v1", "ReachGoal-v0", "ReachGoal-v1", "ObstacleAvoid-v0"] {
        let (s, r) = app.get(&format!("/api/envs/{id}/check")).await;
        assert_eq!(s, 200, "{r}");
        assert_eq!(r["env_id"], id);
        assert!(r["errors"].as_array().unwrap().is_empty(), "{id}: {r}");
        assert!(r["passed"].as_array().unwrap().len() >= 5, "{id}: {r}");
        assert!(r["text"].as_str().unwrap().contains("check_env"), "{r}");
    }
    let (s, e) = app.get("/api/envs/Nope-v0/check").await;
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("unknown_env")));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn policies_are_compared_on_the_same_seeds() {
    let app = spawn(1, None).await;
    let body = json!({"policies": ["random", "reactive", "potential"], "n_eval_episodes": 20, "n_trajectories": 2});
    let (s, c) = app.post("/api/envs/ObstacleAvoid-v0/compare", body, "ana").await;
    assert_eq!(s, 200, "{c}");
    assert_eq!(
        (c["seed"].as_u64(), c["n_eval_episodes"].as_u64()),
        (Some(1_000_000), Some(20))
    );
    let lines = c["policies"].as_array().unwrap();
    assert_eq!(
        lines.iter().map(|l| l["policy"].as_str().unwrap()).collect::<Vec<_>>(),
        ["random", "reactive", "potential"]
    );
    let potential = &lines[2];
    assert!(potential["success_rate"].as_f64().unwrap() > lines[0]["success_rate"].as_f64().unwrap());
    // Time to the goal and path length are over the successful episodes.
    let r = &potential["result"];
    let wins: Vec<usize> = (0..20).filter(|&k| r["episode_successes"][k] == true).collect();
    let mean_steps = wins
        .iter()
        .map(|&k| r["episode_lengths"][k].as_f64().unwrap())
        .sum::<f64>()
        / wins.len() as f64;
    assert!((potential["mean_time_to_goal"].as_f64().unwrap() - 0.1 * mean_steps).abs() < 1e-9);
    assert!(potential["mean_path_length"].as_f64().unwrap() > 1.0);
    // The same seeds: every policy's first trajectory starts in the same place.
    let start = |l: &Value| l["result"]["trajectories"][0]["states"][0].clone();
    assert_eq!(start(&lines[0]), start(&lines[2]));

    let job = app.create(small(2048), "ana").await;
    app.wait_status(job, &["finished"]).await;
    for (env, body, code) in [
        (
            "ObstacleAvoid-v0",
            json!({"policies": ["proportional-x"]}),
            "unknown_policy",
        ),
        ("ObstacleAvoid-v0", json!({"policies": [{"job": job}]}), "env_mismatch"),
        ("ObstacleAvoid-v0", json!({"policies": []}), "invalid_evaluation"),
        (
            "ObstacleAvoid-v0",
            json!({"policies": ["random"], "n_eval_episodes": 0}),
            "invalid_evaluation",
        ),
        ("CartPole-v1", json!({"policies": [{"job": 9999}]}), "job_not_found"),
    ] {
        let (s, e) = app.post(&format!("/api/envs/{env}/compare"), body.clone(), "ana").await;
        assert_eq!(e["error"]["code"], code, "{body} → {s} {e}");
    }
    let (s, c) = app
        .post(
            "/api/envs/CartPole-v1/compare",
            json!({"policies": ["random", {"job": job}], "n_eval_episodes": 5}),
            "ana",
        )
        .await;
    assert_eq!(s, 200, "{c}");
    assert_eq!(c["policies"][1]["policy"], format!("job:{job}"));
    assert!(c["policies"][1]["mean_time_to_goal"].is_null(), "CartPole has no goal");

    // A comparison asked for from a lesson's compare widget is kept, for that student.
    let widget = "07-mini-projeto-desvio-de-obstaculos/comparar";
    let list = |user: &'static str| {
        let app = &app;
        async move { app.get_as(&format!("/api/comparisons?widget={widget}"), user).await }
    };
    assert_eq!(list("ana").await.1["comparisons"], json!([]));
    let body =
        json!({"policies": ["random", "potential"], "n_eval_episodes": 3, "n_trajectories": 1, "widget": widget});
    let (s, first) = app
        .post("/api/envs/ObstacleAvoid-v0/compare", body.clone(), "ana")
        .await;
    assert_eq!(s, 200, "{first}");
    assert_eq!(first["widget"], widget);
    let (_, second) = app.post("/api/envs/ObstacleAvoid-v0/compare", body, "ana").await;
    let (s, listed) = list("ana").await;
    assert_eq!(s, 200, "{listed}");
    let listed = listed["comparisons"].as_array().unwrap().clone();
    assert_eq!(listed, vec![second.clone(), first.clone()], "newest first, as answered");
    assert_eq!(
        list("bia").await.1["comparisons"],
        json!([]),
        "another student's are not listed"
    );
    let (s, page) = app
        .get_as(&format!("/api/comparisons?widget={widget}&limit=1"), "ana")
        .await;
    assert_eq!((s, page["next_before"].as_i64()), (200, second["id"].as_i64()));
    let (s, e) = app
        .post(
            "/api/envs/ObstacleAvoid-v0/compare",
            json!({"policies": ["random"], "widget": "07-mini-projeto-desvio-de-obstaculos/treino"}),
            "ana",
        )
        .await;
    assert_eq!(
        (s, e["error"]["code"].as_str()),
        (422, Some("invalid_widget")),
        "a playground is not a compare widget: {e}"
    );
    let (s, e) = app.get_as("/api/comparisons", "ana").await;
    assert_eq!((s, e["error"]["field"].as_str()), (400, Some("widget")));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn progress_counts_lessons_read_to_the_end_and_what_was_done_in_their_widgets() {
    let app = spawn(2, None).await;
    let slug = "00-playground";
    let line = |p: &Value| {
        p["lessons"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["slug"] == slug)
            .unwrap()
            .clone()
    };
    let (s, p) = app.get_as("/api/progress", "ana").await;
    assert_eq!(s, 200, "{p}");
    assert!(
        p["lessons"].as_array().unwrap().len() >= 10,
        "every part of the module has a lesson: {p}"
    );
    assert_eq!((p["done"].as_u64(), p["name"].as_str()), (Some(0), Some("ana")));
    let l = line(&p);
    assert_eq!((l["opened"].as_bool(), l["read"].as_bool()), (Some(false), Some(false)));
    let widgets: Vec<&str> = l["activities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["widget"].as_str().unwrap())
        .collect();
    assert_eq!(widgets, ["00-playground/cartpole", "00-playground/reachgoal"], "{l}");

    let visit = |read: bool| {
        let app = &app;
        async move {
            app.client
                .post(format!("{}/api/progress/visits", app.url))
                .bearer_auth(app.token("ana").await)
                .json(&json!({ "slug": slug, "read": read }))
                .send()
                .await
                .unwrap()
                .status()
                .as_u16()
        }
    };
    assert_eq!(visit(false).await, 204);
    let (_, p) = app.get_as("/api/progress", "ana").await;
    assert_eq!(
        (line(&p)["opened"].as_bool(), line(&p)["read"].as_bool()),
        (Some(true), Some(false)),
        "opening a lesson is not reading it"
    );
    assert_eq!(visit(true).await, 204);
    assert_eq!(visit(false).await, 204);
    let (_, p) = app.get_as("/api/progress", "ana").await;
    assert_eq!(line(&p)["read"], true, "a read stays read: {p}");
    assert_eq!(line(&p)["done"], false);

    let (s, e) = app
        .post("/api/progress/visits", json!({"slug": "nao-existe"}), "ana")
        .await;
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("lesson_not_found")));
    let anonymous = app
        .client
        .post(format!("{}/api/progress/visits", app.url))
        .json(&json!({ "slug": slug }))
        .send()
        .await
        .unwrap();
    assert_eq!(
        anonymous.status().as_u16(),
        401,
        "a visit by nobody signed in is nobody's progress (the default client is the instructor's)"
    );

    // A finished job on the same env, from elsewhere, is not this lesson's work.
    let elsewhere = app.create(small(2048), "ana").await;
    let mut from_lesson_02 = small(2048);
    from_lesson_02["widget"] = json!("02-instalacao-e-primeiro-codigo/curso");
    let other_lesson = app.create(from_lesson_02, "ana").await;
    app.wait_status(elsewhere, &["finished"]).await;
    app.wait_status(other_lesson, &["finished"]).await;
    let (_, p) = app.get_as("/api/progress", "ana").await;
    assert!(
        line(&p)["activities"]
            .as_array()
            .unwrap()
            .iter()
            .all(|a| a["done"] == false),
        "{}",
        line(&p)
    );

    let mut cartpole = small(2048);
    cartpole["widget"] = json!("00-playground/cartpole");
    let id = app.create(cartpole, "ana").await;
    app.wait_status(id, &["finished"]).await;
    let (_, p) = app.get_as("/api/progress", "ana").await;
    let done: Vec<bool> = line(&p)["activities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["done"].as_bool().unwrap())
        .collect();
    assert_eq!(done, [true, false], "{}", line(&p));
    assert_eq!(line(&p)["done"], false);

    let reach = json!({"env": "ReachGoal-v1", "hyperparameters": {"n_steps": 256, "n_epochs": 1}, "total_timesteps": 512,
        "widget": "00-playground/reachgoal"});
    let id = app.create(reach, "ana").await;
    app.wait_status(id, &["finished"]).await;
    let (_, p) = app.get_as("/api/progress", "ana").await;
    assert_eq!(line(&p)["done"], true, "{p}");
    assert!(p["done"].as_u64().unwrap() >= 1);
    let (_, bia) = app.get_as("/api/progress", "bia").await;
    assert_eq!(line(&bia)["read"], false, "progress is per student");
    assert!(line(&bia)["activities"]
        .as_array()
        .unwrap()
        .iter()
        .all(|a| a["done"] == false));
    app.shutdown().await;
}

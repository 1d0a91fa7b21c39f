//! The rosbridge client against a scripted loopback bridge: request frames, parsing, ids,
//! timeouts, closed connections and actions judged by their status.

use super::*;
use serde_json::json;
use tokio::net::TcpListener;
use tokio::time::timeout;

const LIMIT: Duration = Duration::from_secs(20);

#[test]
fn request_frames_golden() {
    let args = json!({"a": 1});
    assert_eq!(
        call_service_frame("call_service:/compute_ik:1", "/compute_ik", &args).to_string(),
        r#"{"args":{"a":1},"id":"call_service:/compute_ik:1","op":"call_service","service":"/compute_ik"}"#
    );
    assert_eq!(
        send_action_goal_frame(
            "g1",
            "/execute_trajectory",
            "moveit_msgs/action/ExecuteTrajectory",
            &args
        ),
        json!({"op": "send_action_goal", "id": "g1", "action": "/execute_trajectory",
               "action_type": "moveit_msgs/action/ExecuteTrajectory", "args": {"a": 1}, "feedback": true})
    );
    assert_eq!(
        cancel_action_goal_frame("g1", "/execute_trajectory"),
        json!({"op": "cancel_action_goal", "id": "g1", "action": "/execute_trajectory"})
    );
    assert_eq!(
        subscribe_frame("s1", "/joint_states", "sensor_msgs/msg/JointState", 50),
        json!({"op": "subscribe", "id": "s1", "topic": "/joint_states", "type": "sensor_msgs/msg/JointState",
               "throttle_rate": 50, "queue_length": 1})
    );
    assert_eq!(
        unsubscribe_frame("s1", "/joint_states"),
        json!({"op": "unsubscribe", "id": "s1", "topic": "/joint_states"})
    );
}

#[test]
fn replies_parse() {
    assert_eq!(
        parse_incoming(r#"{"op":"service_response","id":"a","service":"/s","values":{"x":1},"result":true}"#).unwrap(),
        Incoming::ServiceResponse {
            id: "a".into(),
            values: json!({"x": 1}),
            result: true
        }
    );
    assert_eq!(
        parse_incoming(
            r#"{"op":"service_response","id":"a","service":"/s","values":"Service /s does not exist",
                "result":false}"#
        )
        .unwrap(),
        Incoming::ServiceResponse {
            id: "a".into(),
            values: json!("Service /s does not exist"),
            result: false
        }
    );
    assert_eq!(
        parse_incoming(r#"{"op":"action_feedback","id":"g","action":"/a","values":{"state":"MONITOR"}}"#).unwrap(),
        Incoming::ActionFeedback {
            id: "g".into(),
            values: json!({"state": "MONITOR"})
        }
    );
    // result true with status ABORTED is a failure: the status decides.
    let Incoming::ActionResult { id, result } = parse_incoming(
        r#"{"op":"action_result","id":"g","action":"/a","values":{"error_code":{"val":-4}},"status":6,
            "result":true}"#,
    )
    .unwrap() else {
        panic!("not an action result")
    };
    assert_eq!(id, "g");
    assert!(!result.succeeded());
    assert_eq!(result.status_name(), "ABORTED (6)");
    assert!(result.result);
    let Incoming::ActionResult { result, .. } = parse_incoming(
        r#"{"op":"action_result","id":"g","action":"/a","values":"Action goal was rejected","status":0,
            "result":false}"#,
    )
    .unwrap() else {
        panic!("not an action result")
    };
    assert_eq!(result.status, STATUS_UNKNOWN);
    assert_eq!(result.values, json!("Action goal was rejected"));
    // The pre-#953 shape: status inside values.
    let Incoming::ActionResult { result, .. } = parse_incoming(
        r#"{"op":"action_result","id":"g","action":"/a","values":{"status":4,"result":{"error_code":{"val":1}}},
            "result":true}"#,
    )
    .unwrap() else {
        panic!("not an action result")
    };
    assert!(result.succeeded());
    assert_eq!(result.values, json!({"error_code": {"val": 1}}));
    assert_eq!(
        parse_incoming(r#"{"op":"publish","topic":"/t","msg":{"mode":1}}"#).unwrap(),
        Incoming::Publish {
            topic: "/t".into(),
            msg: json!({"mode": 1})
        }
    );
    assert_eq!(
        parse_incoming(r#"{"op":"status","level":"error","msg":"call_service: bad","id":"a"}"#).unwrap(),
        Incoming::Status {
            id: Some("a".into()),
            level: "error".into(),
            msg: "call_service: bad".into()
        }
    );
    assert_eq!(
        parse_incoming(r#"{"op":"png","data":"x"}"#).unwrap(),
        Incoming::Other("png".into())
    );
    for bad in [
        "not json",
        "[1]",
        r#"{"id":"a"}"#,
        r#"{"op":"service_response","id":"a","values":{}}"#,
        r#"{"op":"service_response","id":7,"result":true}"#,
        r#"{"op":"action_result","id":"g","status":"4","result":true}"#,
        r#"{"op":"action_result","id":"g","status":1e40,"result":true}"#,
        r#"{"op":"publish","msg":{}}"#,
    ] {
        assert!(parse_incoming(bad).is_err(), "{bad}");
    }
}

#[test]
fn the_timeout_names_the_causes() {
    assert_eq!(
        no_answer("call_service", "/compute_ik", Duration::from_millis(2500)).to_string(),
        "no answer from rosbridge within 2.5 s to call_service /compute_ik: rosbridge < 2.0, a missing server, \
         or a bad request (see the bridge's log)"
    );
    assert_eq!(seconds_text(Duration::from_secs(5)), "5");
}

/// A scripted server: for each text frame, `answer` gives the frames to send back.
async fn script_server(
    answer: impl Fn(&Value) -> Vec<Value> + Send + 'static,
) -> (String, tokio::task::JoinHandle<()>) {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("ws://{}", listener.local_addr().unwrap());
    let task = tokio::spawn(async move {
        let (stream, _) = listener.accept().await.unwrap();
        let mut ws = tokio_tungstenite::accept_async(stream).await.unwrap();
        while let Some(Ok(msg)) = ws.next().await {
            let Message::Text(text) = msg else { continue };
            let v: Value = serde_json::from_str(text.as_str()).unwrap();
            for reply in answer(&v) {
                if reply == json!("close") {
                    let _ = ws.close(None).await;
                    return;
                }
                ws.send(Message::text(reply.to_string())).await.unwrap();
            }
        }
    });
    (url, task)
}

#[tokio::test]
async fn concurrent_calls_get_their_own_answers() {
    // Answers every call in reverse order of arrival, after three have come, plus a stray one.
    let pending = Arc::new(Mutex::new(Vec::<Value>::new()));
    let (url, _server) = script_server(move |v| {
        let mut p = pending.lock().unwrap();
        p.push(v.clone());
        if p.len() < 3 {
            return vec![];
        }
        let mut out =
            vec![json!({"op": "service_response", "id": "nobody", "service": "/x", "values": {}, "result": true})];
        for r in p.drain(..).rev() {
            out.push(json!({"op": "service_response", "id": r["id"], "service": r["service"],
                            "values": {"echo": r["args"]["n"]}, "result": true}));
        }
        out
    })
    .await;
    let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
    let calls: Vec<_> = (0..3)
        .map(|n| {
            let b = bridge.clone();
            tokio::spawn(async move { b.call_service("/echo", json!({"n": n}), LIMIT).await })
        })
        .collect();
    for (n, call) in calls.into_iter().enumerate() {
        let values = timeout(LIMIT, call).await.unwrap().unwrap().unwrap();
        assert_eq!(values, json!({"echo": n}));
    }
    let ids: Vec<Value> = bridge.sent_log().iter().map(|f| f["id"].clone()).collect();
    assert_eq!(ids.len(), 3);
    assert!(ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2]);
    assert_eq!(bridge.sent_count(), 3);
}

#[tokio::test]
async fn failures_timeouts_and_status_errors() {
    let (url, _server) = script_server(|v| match v["service"].as_str() {
        Some("/fails") => vec![json!({"op": "service_response", "id": v["id"], "service": "/fails",
                                      "values": "Service /fails does not exist", "result": false})],
        Some("/status") => vec![json!({"op": "status", "level": "error", "id": v["id"], "msg": "bad args"})],
        Some("/garbled") => vec![json!({"op": "service_response", "id": v["id"], "values": {}})],
        _ => vec![],
    })
    .await;
    let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
    let e = bridge.call_service("/fails", json!({}), LIMIT).await.unwrap_err();
    assert_eq!(
        e.to_string(),
        "rosbridge: call_service /fails failed: Service /fails does not exist"
    );
    let e = bridge.call_service("/status", json!({}), LIMIT).await.unwrap_err();
    assert_eq!(e.to_string(), "rosbridge error for call_service /status: bad args");
    let e = bridge.call_service("/garbled", json!({}), LIMIT).await.unwrap_err();
    assert!(
        e.to_string().contains("unreadable answer to call_service /garbled"),
        "{e}"
    );
    let started = Instant::now();
    let e = bridge
        .call_service("/silent", json!({}), Duration::from_millis(200))
        .await
        .unwrap_err();
    assert!(started.elapsed() < Duration::from_secs(5));
    assert_eq!(
        e.to_string(),
        no_answer("call_service", "/silent", Duration::from_millis(200)).to_string()
    );
    assert!(bridge.closed().is_none());
}

#[tokio::test]
async fn a_closed_socket_fails_everything_pending_at_once() {
    let (url, _server) = script_server(|v| {
        if v["service"] == "/close" {
            vec![json!("close")]
        } else {
            vec![]
        }
    })
    .await;
    let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
    let waiting = {
        let b = bridge.clone();
        tokio::spawn(async move { b.call_service("/slow", json!({}), Duration::from_secs(600)).await })
    };
    let goal = bridge
        .send_action_goal("/execute_trajectory", "moveit_msgs/action/ExecuteTrajectory", json!({}))
        .await
        .unwrap();
    // Let the first two reach the server before the one that closes it.
    tokio::time::sleep(Duration::from_millis(100)).await;
    let e = timeout(
        LIMIT,
        bridge.call_service("/close", json!({}), Duration::from_secs(600)),
    )
    .await
    .unwrap()
    .unwrap_err();
    assert!(e.to_string().contains("rosbridge closed the connection"), "{e}");
    let e = timeout(LIMIT, waiting).await.unwrap().unwrap().unwrap_err();
    assert!(e.to_string().contains("closed during call_service /slow"), "{e}");
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_UNKNOWN);
    assert!(!result.result);
    assert!(
        result
            .values
            .as_str()
            .unwrap()
            .contains("closed during send_action_goal")
    );
    assert!(bridge.closed().unwrap().contains("rosbridge closed the connection"));
    let e = bridge.call_service("/after", json!({}), LIMIT).await.unwrap_err();
    assert!(e.to_string().contains("is closed"), "{e}");
    assert!(bridge.subscribe("/t", "std_msgs/msg/String", 0).await.is_err());
}

#[tokio::test]
async fn goals_and_subscriptions_route_by_id_and_topic() {
    let (url, _server) = script_server(|v| match v["op"].as_str() {
        Some("send_action_goal") => vec![
            json!({"op": "action_feedback", "id": v["id"], "action": v["action"], "values": {"state": "MONITOR"}}),
            json!({"op": "action_result", "id": "someone else", "action": v["action"], "values": {},
                   "status": 4, "result": true}),
            json!({"op": "action_result", "id": v["id"], "action": v["action"],
                   "values": {"error_code": {"val": -4}}, "status": 6, "result": true}),
        ],
        Some("subscribe") => vec![json!({"op": "publish", "topic": v["topic"], "msg": {"mode": 7}})],
        _ => vec![],
    })
    .await;
    let bridge = timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().unwrap();
    let mut goal = bridge
        .send_action_goal(
            "/execute_trajectory",
            "moveit_msgs/action/ExecuteTrajectory",
            json!({"trajectory": {}}),
        )
        .await
        .unwrap();
    let feedback = timeout(LIMIT, goal.feedback.recv()).await.unwrap().unwrap();
    assert_eq!(feedback, json!({"state": "MONITOR"}));
    let result = timeout(LIMIT, goal.result).await.unwrap().unwrap();
    assert_eq!(result.status, STATUS_ABORTED);
    assert!(!result.succeeded());
    assert_eq!(timeout(LIMIT, goal.feedback.recv()).await.unwrap(), None);
    bridge
        .cancel_action_goal("/execute_trajectory", &goal.id)
        .await
        .unwrap();
    let mut sub = bridge
        .subscribe(
            "/io_and_status_controller/robot_mode",
            "ur_dashboard_msgs/msg/RobotMode",
            100,
        )
        .await
        .unwrap();
    timeout(LIMIT, sub.latest.wait_for(Option::is_some))
        .await
        .unwrap()
        .unwrap();
    let (msg, _) = sub.latest.borrow().clone().unwrap();
    assert_eq!(msg, json!({"mode": 7}));
    let sub_id = sub.id().to_string();
    drop(sub);
    let log = bridge.sent_log();
    assert_eq!(log.len(), 4);
    assert_eq!(log[1], cancel_action_goal_frame(&goal.id, "/execute_trajectory"));
    assert_eq!(
        log[3],
        unsubscribe_frame(&sub_id, "/io_and_status_controller/robot_mode")
    );
}

#[tokio::test]
async fn connect_refuses_other_schemes_and_dead_ports() {
    let e = Bridge::connect("wss://example.org:9090", LIMIT).await.unwrap_err();
    assert!(e.to_string().contains("not a ws:// URL"));
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("ws://{}", listener.local_addr().unwrap());
    drop(listener);
    assert!(timeout(LIMIT, Bridge::connect(&url, LIMIT)).await.unwrap().is_err());
}

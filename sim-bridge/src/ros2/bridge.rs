//! `sim-bridge ros2`: the RoboMaster robots' ROS 2 topics in, the
//! wheelchair's decisions out to ROS 2.
//!
//! In: the configured topics (rmw_zenoh or zenoh-bridge-ros2dds layout)
//! are converted by [`crate::ros2::inputs::Converter`] and republished on
//! this project's keys (`<p>/wheelchair/rsu/ranges`, the cameras' `frame`
//! keys, `<p>/truth/tracker`), where the agents admit them like any other
//! input. Out: every `<p>/wheelchair/decision` becomes a std_msgs/Bool
//! (`safe_to_cross`: true only on CROSS) and a std_msgs/String (JSON with
//! verdict, mode, danger, tick) under the wheelchair's namespace, with the
//! rmw_zenoh attachment and the liveliness tokens `ros2 topic list` reads
//! (in the ros2dds layout, the route tokens a zenoh-bridge-ros2dds reads).
//!
//! rmw_zenoh keys and tokens carry each robot's distribution's type-hash
//! field, per robot: `[ros2] distro` for the wheelchair robot (its inputs,
//! the tracker's and the decision outputs), `drone_distro` for the drone
//! robot (its camera). With `auto` each is recognised from that robot's own
//! tokens, and that robot's subscription tokens (and, for the wheelchair,
//! the decision outputs) are declared once it is.
//!
//! A separate process and not part of the wheelchair: the decider stays
//! free of ROS and of OpenCV (raw images are JPEG-encoded here).

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, Result};
use crossing_core::danger::Verdict;
use crossing_core::Source;
use crossing_net::process::{write_json_atomic, Lifetime, Wake};
use crossing_net::session::{process_epoch, wall_now, NetArgs};
use crossing_ros2::msgs::{Bool, RosMessage, StringMsg};
use crossing_ros2::rmw_zenoh::{self, qualified_name, Attachment, Distro, EntityKind, NodeId};
use crossing_ros2::ros2dds::{self, Route};
use crossing_ros2::Refusal;
use crossing_wire::wire::{self, DecisionMsg};
use zenoh::qos::{CongestionControl, Priority};

use crate::ros2::inputs::{Converter, Layout, Output, Role, Ros2Config};

/// `sim-bridge ros2` options.
#[derive(Debug, clap::Args)]
pub struct Ros2Args {
    /// The project's Zenoh network (where the agents are).
    #[command(flatten)]
    pub net: NetArgs,
    /// TOML file with a `[ros2]` table (topic names, namespaces, layout); default: robomaster_ros names.
    #[arg(long, value_name = "FILE")]
    pub ros2_config: Option<PathBuf>,
    /// Reach ROS 2 through a second session in client mode to these endpoints
    /// (rmw_zenohd, e.g. tcp/192.168.1.10:7447); default: the project's session.
    #[arg(long = "ros-connect", value_name = "ENDPOINT")]
    pub ros_connect: Vec<String>,
    /// Do not publish the decisions to ROS 2.
    #[arg(long)]
    pub no_decisions: bool,
    /// Write counters here (JSON) every 200 ms and at the end.
    #[arg(long, value_name = "FILE")]
    pub status_file: Option<PathBuf>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
}

/// One ROS 2 sample as received.
struct Incoming {
    topic: String,
    key: String,
    payload: Vec<u8>,
    attachment: Option<Vec<u8>>,
}

/// Checks an rmw_zenoh sample's key and attachment; `Ok` when it may be decoded.
pub fn admit_rmw_sample(
    cfg: &Ros2Config,
    role: Role,
    key: &str,
    attachment: Option<&[u8]>,
) -> Result<(), Refusal> {
    let k = rmw_zenoh::parse_data_key(key).ok_or(Refusal::WrongTypeName)?;
    if k.dds_type != crossing_ros2::msgs::dds_type_name(role.ros_type()) {
        return Err(Refusal::WrongTypeName);
    }
    if !cfg.hash_ok(role, k.type_hash) {
        return Err(Refusal::WrongTypeHash);
    }
    let a = attachment.ok_or(Refusal::MissingAttachment)?;
    Attachment::decode(a)?;
    Ok(())
}

/// A ROS 2 publisher of one topic with its sequence numbers and GID.
struct RosPub {
    key: String,
    gid: [u8; 16],
    seq: i64,
    rmw: bool,
}

impl RosPub {
    async fn put(&mut self, s: &zenoh::Session, cdr: Vec<u8>) -> Result<()> {
        self.seq += 1;
        let mut put = s
            .put(self.key.clone(), cdr)
            .congestion_control(CongestionControl::Drop)
            .priority(Priority::DataHigh);
        if self.rmw {
            put = put.attachment(
                Attachment {
                    seq: self.seq,
                    time_ns: wall_now().0,
                    gid: self.gid,
                }
                .encode(),
            );
        }
        put.await
            .map_err(|e| anyhow!("publishing {}: {e}", self.key))
    }
}

/// The status text of a decision (JSON inside std_msgs/String).
pub fn status_text(d: &DecisionMsg) -> String {
    serde_json::json!({
        "verdict": if d.verdict == Verdict::Cross { "CROSS" } else { "WAIT" },
        "mode": d.mode,
        "danger": d.danger,
        "tick": d.tick,
        "time_ns": d.time_ns,
    })
    .to_string()
}

/// A liveliness token of the node and its entities (rmw_zenoh layout).
type Token = zenoh::liveliness::LivelinessToken;

/// The graph entities of the bridge, announced once the distribution is
/// known: the node, its entity counter and every token declared.
struct Graph {
    node: NodeId,
    entity: u32,
    tokens: Vec<Token>,
    /// The distribution the drone's subscriptions are declared for (`None`: not yet recognised).
    drone_distro: Option<Distro>,
}

impl Graph {
    /// Declares the token of a publisher or subscription of `topic`
    /// (`ros_type`): rmw_zenoh's entity token with `distro`'s hash field,
    /// or in the ros2dds layout the plugin's route token.
    async fn announce(
        &mut self,
        ros: &zenoh::Session,
        cfg: &Ros2Config,
        distro: Distro,
        kind: EntityKind,
        topic: &str,
        ros_type: &str,
    ) -> Result<String> {
        self.entity += 1;
        let token = match cfg.layout {
            Layout::RmwZenoh => self.node.entity_token(
                kind,
                self.entity,
                topic,
                &crossing_ros2::msgs::dds_type_name(ros_type),
                distro
                    .hash_field(ros_type)
                    .unwrap_or(rmw_zenoh::HASH_NOT_SUPPORTED),
            ),
            Layout::Ros2dds => ros2dds::route_token(
                match kind {
                    EntityKind::Publisher => Route::Publisher,
                    EntityKind::Subscription => Route::Subscription,
                },
                &self.node.zid,
                topic.trim_matches('/'),
                ros_type,
                &ros2dds::qos_field(
                    10,
                    Distro::Jazzy
                        .hash_field(ros_type)
                        .filter(|_| distro == Distro::Jazzy),
                ),
            ),
        };
        self.tokens
            .push(crossing_net::process::declare_token(ros, token.clone()).await?);
        Ok(token)
    }
}

/// The subscription tokens of the configured inputs of one robot, the
/// drone's (`drone`) or the wheelchair's with the tracker's (what makes
/// robomaster_ros's on-demand camera stream).
async fn announce_inputs(
    ros: &zenoh::Session,
    cfg: &Ros2Config,
    distro: Distro,
    drone: bool,
    graph: &mut Graph,
) -> Result<()> {
    for (topic, role) in cfg.topics() {
        if role.is_drone() != drone {
            continue;
        }
        graph
            .announce(
                ros,
                cfg,
                distro,
                EntityKind::Subscription,
                &topic,
                role.ros_type(),
            )
            .await?;
    }
    Ok(())
}

/// One subscriber per configured input topic, each forwarding into `tx`
/// (a full queue counts in `dropped`).
async fn subscribe_inputs(
    ros: &zenoh::Session,
    cfg: &Ros2Config,
    tx: tokio::sync::mpsc::Sender<Incoming>,
    dropped: &Arc<AtomicU64>,
) -> Result<Vec<zenoh::pubsub::Subscriber<()>>> {
    let mut subs = Vec::new();
    for (topic, role) in cfg.topics() {
        let key = cfg.subscribe_key(&topic, role);
        let tx = tx.clone();
        let dropped = dropped.clone();
        let t = topic.clone();
        subs.push(
            ros.declare_subscriber(key.clone())
                .callback(move |s| {
                    let inc = Incoming {
                        topic: t.clone(),
                        key: s.key_expr().as_str().to_owned(),
                        payload: s.payload().to_bytes().into_owned(),
                        attachment: s.attachment().map(|a| a.to_bytes().into_owned()),
                    };
                    if tx.try_send(inc).is_err() {
                        dropped.fetch_add(1, Ordering::Relaxed);
                    }
                })
                .await
                .map_err(|e| anyhow!("subscribing {key}: {e}"))?,
        );
        tracing::info!(topic, key, ?role, "ROS 2 input");
    }
    Ok(subs)
}

/// The two decision outputs (`safe_to_cross`, the status text) under the
/// wheelchair's namespace, on `distro`'s keys, each announced by a
/// publisher token.
async fn decision_publishers(
    ros: &zenoh::Session,
    cfg: &Ros2Config,
    distro: Distro,
    graph: &mut Graph,
) -> Result<Vec<RosPub>> {
    let rmw = cfg.layout == Layout::RmwZenoh;
    let mut pubs = Vec::new();
    let ns = &cfg.wheelchair_namespace;
    for (topic, ros_type, dds) in [
        (
            qualified_name(ns, &cfg.safe_topic),
            Bool::ROS_TYPE,
            Bool::dds_type(),
        ),
        (
            qualified_name(ns, &cfg.status_topic),
            StringMsg::ROS_TYPE,
            StringMsg::dds_type(),
        ),
    ] {
        let hash = distro
            .hash_field(ros_type)
            .unwrap_or(rmw_zenoh::HASH_NOT_SUPPORTED);
        let token = graph
            .announce(ros, cfg, distro, EntityKind::Publisher, &topic, ros_type)
            .await?;
        let key = if rmw {
            rmw_zenoh::topic_key(cfg.domain, &topic, &dds, hash)
        } else {
            topic.trim_matches('/').to_owned()
        };
        tracing::info!(topic, key, ros_type, ?distro, "ROS 2 output");
        pubs.push(RosPub {
            key,
            gid: rmw_zenoh::gid_for(&token),
            seq: 0,
            rmw,
        });
    }
    Ok(pubs)
}

/// The session on the ROS 2 side: the project's own, or with
/// `--ros-connect` a client session to those endpoints.
async fn ros_session(a: &Ros2Args, project: &zenoh::Session) -> Result<zenoh::Session> {
    if a.ros_connect.is_empty() {
        return Ok(project.clone());
    }
    NetArgs {
        mode: crossing_net::session::ZenohMode::Client,
        connect: a.ros_connect.clone(),
        listen: Vec::new(),
        multicast: false,
        zenoh_config: None,
        ..a.net.clone()
    }
    .open()
    .await
}

/// One received ROS 2 sample converted to the project's message: the index
/// of its feed publisher and the encoded bytes (`None`: refused, counted,
/// or not yet a whole reading).
fn convert_input(
    cfg: &Ros2Config,
    conv: &mut Converter,
    inc: &Incoming,
) -> Option<(usize, Vec<u8>)> {
    if cfg.layout == Layout::RmwZenoh {
        if let Some(role) = conv.role(&inc.topic) {
            if let Err(r) = admit_rmw_sample(cfg, role, &inc.key, inc.attachment.as_deref()) {
                conv.refusals.count(r);
                return None;
            }
        }
    }
    Some(
        match conv.on_message(&inc.topic, &inc.payload, wall_now().0)? {
            Output::Rsu(r) => (0, wire::encode(&r)),
            Output::Frame(f) => {
                let i = if f.source == Source::DroneCamera {
                    2
                } else {
                    1
                };
                (i, wire::encode(&f))
            }
            Output::Truth(t) => (3, wire::encode(&t)),
        },
    )
}

/// The bridge's counters as JSON (`--status-file`, the end event).
fn status_json(
    conv: &Converter,
    fwd: &[u64; 4],
    out: &Outputs,
    drone_distro: Option<Distro>,
    dropped: u64,
) -> serde_json::Value {
    let decisions_out = out.sent;
    serde_json::json!({
        "distro": out.distro,
        "drone_distro": drone_distro,
        "decisions_before_distro": out.before_distro,
        "refusals": conv.refusals.to_json(),
        "refused_total": conv.refusals.total(),
        "unknown_topics": conv.unknown_topics,
        "ranges": conv.ranges.counts,
        "forwarded": {"rsu": fwd[0], "wheelchair_frames": fwd[1], "drone_frames": fwd[2], "truth": fwd[3]},
        "decisions_out": decisions_out,
        "queue_dropped": dropped,
    })
}

/// Fires when the bridge's lifetime ends (`--duration`, SIGINT, SIGTERM).
fn stop_signal(duration: Option<f64>) -> Result<tokio::sync::oneshot::Receiver<()>> {
    let mut life = Lifetime::new(duration)?;
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    tokio::spawn(async move {
        while life.wait(Duration::from_secs(3600)).await != Wake::Stop {}
        let _ = stop_tx.send(());
    });
    Ok(stop_rx)
}

/// The wheelchair's decisions into `tx` (a full queue counts in `dropped`).
async fn subscribe_decisions(
    project: &zenoh::Session,
    key: &str,
    tx: tokio::sync::mpsc::Sender<DecisionMsg>,
    dropped: Arc<AtomicU64>,
) -> Result<zenoh::pubsub::Subscriber<()>> {
    project
        .declare_subscriber(key.to_owned())
        .callback(move |s| {
            if let Ok(d) = wire::decode::<DecisionMsg>(&s.payload().to_bytes()) {
                if tx.try_send(d).is_err() {
                    dropped.fetch_add(1, Ordering::Relaxed);
                }
            }
        })
        .await
        .map_err(|e| anyhow!("subscribing to decisions: {e}"))
}

/// The decision outputs and what became of the decisions.
struct Outputs {
    /// The distribution the outputs are declared for (`None`: not yet recognised).
    distro: Option<Distro>,
    pubs: Vec<RosPub>,
    /// Decisions published.
    sent: u64,
    /// Decisions that came before the distribution was known (not published).
    before_distro: u64,
}

/// The robots' liveliness tokens, when a robot's distribution is to be
/// recognised (`auto` with the rmw_zenoh layout): a subscriber with history
/// into `tx`.
async fn watch_tokens(
    ros: &zenoh::Session,
    cfg: &Ros2Config,
    tx: tokio::sync::mpsc::Sender<String>,
) -> Result<Option<zenoh::pubsub::Subscriber<()>>> {
    if cfg.layout != Layout::RmwZenoh
        || (cfg.distro != Distro::Auto && cfg.drone_distro != Distro::Auto)
    {
        return Ok(None);
    }
    let key = format!("{}/{}/**", rmw_zenoh::LIVELINESS_PREFIX, cfg.domain);
    let sub = ros
        .liveliness()
        .declare_subscriber(key.clone())
        .history(true)
        .callback(move |s| {
            if s.kind() == zenoh::sample::SampleKind::Put {
                let _ = tx.try_send(s.key_expr().as_str().to_owned());
            }
        })
        .await
        .map_err(|e| anyhow!("subscribing to {key}: {e}"))?;
    Ok(Some(sub))
}

/// Announces the wheelchair's and the tracker's inputs and declares the
/// decision outputs for `distro`.
async fn go_live(
    ros: &zenoh::Session,
    cfg: &Ros2Config,
    distro: Distro,
    graph: &mut Graph,
    out: &mut Outputs,
    decisions: bool,
) -> Result<()> {
    announce_inputs(ros, cfg, distro, false, graph).await?;
    if decisions {
        out.pubs = decision_publishers(ros, cfg, distro, graph).await?;
    }
    out.distro = Some(distro);
    crate::event(serde_json::json!({
        "event": "ros2_distro",
        "distro": distro,
        "outputs": out.pubs.iter().map(|p| p.key.clone()).collect::<Vec<_>>(),
    }));
    Ok(())
}

/// Announces the drone's inputs for `distro`.
async fn drone_live(
    ros: &zenoh::Session,
    cfg: &Ros2Config,
    distro: Distro,
    graph: &mut Graph,
) -> Result<()> {
    announce_inputs(ros, cfg, distro, true, graph).await?;
    graph.drone_distro = Some(distro);
    crate::event(serde_json::json!({
        "event": "ros2_drone_distro",
        "distro": distro,
    }));
    Ok(())
}

/// The fully qualified input topics of one robot (the drone's with
/// `drone`, else the wheelchair's own, without the tracker's), by which its
/// tokens are recognised besides its namespace.
fn robot_topics(cfg: &Ros2Config, drone: bool) -> Vec<String> {
    cfg.topics()
        .into_iter()
        .filter(|(_, r)| {
            r.is_drone() == drone && !matches!(r, Role::WheelchairPose | Role::CarPose)
        })
        .map(|(t, _)| t)
        .collect()
}

/// Runs the bridge.
pub async fn run(a: Ros2Args) -> Result<()> {
    let cfg = match &a.ros2_config {
        Some(p) => Ros2Config::load(p)?,
        None => Ros2Config::default(),
    };
    let keys = a.net.keys();
    let project = a.net.open().await?;
    let ros = ros_session(&a, &project).await?;
    let mut graph = Graph {
        node: NodeId {
            domain: cfg.domain,
            zid: ros.zid().to_string(),
            node_id: 0,
            namespace: format!("/{}", cfg.wheelchair_namespace.trim_matches('/')),
            name: cfg.node_name.clone(),
        },
        entity: 0,
        tokens: Vec::new(),
        drone_distro: None,
    };
    if cfg.layout == Layout::RmwZenoh {
        let t = graph.node.node_token();
        graph
            .tokens
            .push(crossing_net::process::declare_token(&ros, t).await?);
    }

    // In: one subscriber per topic, feeding one channel.
    let (tx, mut rx) = tokio::sync::mpsc::channel::<Incoming>(512);
    let dropped = Arc::new(AtomicU64::new(0));
    let subs = subscribe_inputs(&ros, &cfg, tx, &dropped).await?;

    let feeds = crossing_net::session::declare_feed_publishers(
        &project,
        &[
            keys.rsu_ranges(),
            keys.wheelchair_camera_frame(),
            keys.drone_camera_frame(),
            keys.truth(),
        ],
    )
    .await?;

    // Out: decisions to ROS 2, once the distribution is known.
    let (dtx, mut drx) = tokio::sync::mpsc::channel::<DecisionMsg>(256);
    let _decision_sub = if a.no_decisions {
        None
    } else {
        Some(subscribe_decisions(&project, &keys.decision(), dtx, dropped.clone()).await?)
    };
    let mut out = Outputs {
        distro: None,
        pubs: Vec::new(),
        sent: 0,
        before_distro: 0,
    };
    let (ltx, mut lrx) = tokio::sync::mpsc::channel::<String>(1024);
    let _token_sub = watch_tokens(&ros, &cfg, ltx).await?;
    if cfg.layout == Layout::Ros2dds || cfg.distro != Distro::Auto {
        go_live(
            &ros,
            &cfg,
            cfg.distro,
            &mut graph,
            &mut out,
            !a.no_decisions,
        )
        .await?;
    }
    let drone_topics = robot_topics(&cfg, true);
    // The ros2dds layout has no type-hash field: the drone goes with `distro`.
    let drone_fixed = match cfg.layout {
        Layout::Ros2dds => Some(cfg.distro),
        Layout::RmwZenoh => Some(cfg.drone_distro).filter(|d| *d != Distro::Auto),
    };
    if let Some(d) = drone_fixed.filter(|_| !drone_topics.is_empty()) {
        drone_live(&ros, &cfg, d, &mut graph).await?;
    }
    let own_zid = graph.node.zid.clone();
    let wheelchair_topics = robot_topics(&cfg, false);
    let drone_ns = format!("/{}", cfg.drone_namespace.trim_matches('/'));

    let mut conv = Converter::new(&cfg, process_epoch());
    let mut forwarded = [0u64; 4];
    let status = |conv: &Converter, fwd: &[u64; 4], out: &Outputs, graph: &Graph| {
        status_json(
            conv,
            fwd,
            out,
            graph.drone_distro,
            dropped.load(Ordering::Relaxed),
        )
    };
    crate::event(serde_json::json!({
        "event": "ros2_bridge_ready",
        "zid": ros.zid().to_string(),
        "layout": cfg.layout,
        "distro": out.distro,
        "drone_distro": graph.drone_distro,
        "topics": cfg.topics().into_iter().map(|(t, _)| t).collect::<Vec<_>>(),
        "outputs": out.pubs.iter().map(|p| p.key.clone()).collect::<Vec<_>>(),
    }));
    let mut stop_rx = stop_signal(a.duration)?;
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    loop {
        tokio::select! {
            Some(inc) = rx.recv() => {
                let Some((i, bytes)) = convert_input(&cfg, &mut conv, &inc) else { continue };
                feeds[i].put(bytes).await.map_err(|e| anyhow!("publishing: {e}"))?;
                forwarded[i] += 1;
            }
            Some(token) = lrx.recv() => {
                if out.distro.is_none() {
                    let ns = graph.node.namespace.clone();
                    if let Some(d) = rmw_zenoh::recognise_distro(&token, cfg.domain, &own_zid, &ns, &wheelchair_topics) {
                        tracing::info!(?d, token, "ROS 2 distribution recognised");
                        go_live(&ros, &cfg, d, &mut graph, &mut out, !a.no_decisions).await?;
                    }
                }
                if graph.drone_distro.is_none() && !drone_topics.is_empty() {
                    if let Some(d) = rmw_zenoh::recognise_distro(&token, cfg.domain, &own_zid, &drone_ns, &drone_topics) {
                        tracing::info!(?d, token, "the drone's ROS 2 distribution recognised");
                        drone_live(&ros, &cfg, d, &mut graph).await?;
                    }
                }
            }
            Some(d) = drx.recv() => {
                if out.pubs.is_empty() {
                    out.before_distro += 1;
                    continue;
                }
                let safe = Bool { data: d.verdict == Verdict::Cross }.encode();
                let text = StringMsg { data: status_text(&d) }.encode();
                out.pubs[0].put(&ros, safe).await?;
                out.pubs[1].put(&ros, text).await?;
                out.sent += 1;
            }
            _ = tick.tick() => {
                if let Some(p) = &a.status_file {
                    write_json_atomic(p, &status(&conv, &forwarded, &out, &graph));
                }
            }
            _ = &mut stop_rx => break,
        }
    }
    let st = status(&conv, &forwarded, &out, &graph);
    if let Some(p) = &a.status_file {
        write_json_atomic(p, &st);
    }
    crate::event(serde_json::json!({"event": "ros2_bridge_end", "status": st}));
    drop(graph);
    drop(subs);
    let _ = project.close().await;
    Ok(())
}

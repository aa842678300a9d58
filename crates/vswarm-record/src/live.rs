//! Serving a run live to Foxglove: the foxglove crate's own WebSocket server on the recorder's
//! channels, so a live client sees the same topics and schemas as a recording. Clients that
//! subscribe to the scene after it was logged are sent it again.

use std::net::SocketAddr;
use std::sync::{Arc, Mutex};

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, SinkId, WebSocketServer, WebSocketServerHandle};

use crate::SCENE_TOPIC;
use crate::error::RecordError;

/// Scene subscribers not yet sent the scene.
#[derive(Default)]
struct SceneSubscribers {
    pending: Mutex<Vec<SinkId>>,
}

impl ServerListener for SceneSubscribers {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        if channel.topic() == SCENE_TOPIC
            && let Some(sink) = client.sink_id()
            && let Ok(mut pending) = self.pending.lock()
        {
            pending.push(sink);
        }
    }
}

/// A running Foxglove WebSocket server on a recorder's context; stopped when dropped.
pub struct LiveServer {
    handle: Option<WebSocketServerHandle>,
    subscribers: Arc<SceneSubscribers>,
    address: SocketAddr,
}

impl LiveServer {
    /// Starts serving `context`'s channels at `address` (port 0 picks a free one).
    pub fn start(context: &Arc<Context>, address: SocketAddr) -> Result<Self, RecordError> {
        let subscribers = Arc::new(SceneSubscribers::default());
        let handle = WebSocketServer::new()
            .name("vswarm-twin")
            .context(context)
            .bind(address.ip().to_string(), address.port())
            .listener(subscribers.clone())
            .start_blocking()
            .map_err(|e| RecordError(format!("--live {address}: cannot serve: {e}")))?;
        let address = SocketAddr::new(address.ip(), handle.port());
        Ok(Self {
            handle: Some(handle),
            subscribers,
            address,
        })
    }

    /// The address clients connect to.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.handle.as_ref().map_or(0, |h| h.client_count())
    }

    /// The sinks of clients that subscribed to the scene since the last call.
    pub fn take_scene_subscribers(&self) -> Vec<SinkId> {
        self.subscribers
            .pending
            .lock()
            .map(|mut p| std::mem::take(&mut *p))
            .unwrap_or_default()
    }

    /// Closes every connection and stops the server.
    pub fn stop(mut self) {
        self.shut_down();
    }

    fn shut_down(&mut self) {
        if let Some(handle) = self.handle.take() {
            handle.stop().wait_blocking();
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.shut_down();
    }
}

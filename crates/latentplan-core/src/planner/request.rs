//! What a planner is asked ([`Request`]) and what it answers ([`Candidate`]), before validation.

use std::collections::HashSet;

use glam::DVec2;

use crate::kinematics::Joints;

/// A vertex of a grid planner's path: a latent grid node or one of the two requested endpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NodeId {
    /// The requested start configuration.
    Start,
    /// The requested goal configuration.
    Goal,
    /// Node `k` of the [`super::LatentGrid`].
    Grid(usize),
    /// A sample of the map's image of the latent segment between the vertices on either side
    /// that are not samples ([`LatentMap::follow_step_deg`](crate::latent::LatentMap::follow_step_deg)); never a removed node or an edge's end.
    Along,
}

/// Latent grid nodes and edges a replanning round must avoid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Removed {
    nodes: HashSet<usize>,
    edges: HashSet<(NodeId, NodeId)>,
}

impl Removed {
    /// Removes grid node `k`.
    pub fn remove_node(&mut self, k: usize) -> bool {
        self.nodes.insert(k)
    }

    /// Removes the edge between `a` and `b` (both directions).
    pub fn remove_edge(&mut self, a: NodeId, b: NodeId) -> bool {
        self.edges.insert(Self::key(a, b))
    }

    /// Whether grid node `k` is removed.
    pub fn has_node(&self, k: usize) -> bool {
        self.nodes.contains(&k)
    }

    /// Whether the edge between `a` and `b` is removed.
    pub fn has_edge(&self, a: NodeId, b: NodeId) -> bool {
        !self.edges.is_empty() && self.edges.contains(&Self::key(a, b))
    }

    /// Whether nothing is removed.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty() && self.edges.is_empty()
    }

    fn key(a: NodeId, b: NodeId) -> (NodeId, NodeId) {
        let rank = |n: NodeId| match n {
            NodeId::Start => (0, 0),
            NodeId::Grid(k) => (1, k),
            NodeId::Goal => (2, 0),
            NodeId::Along => (3, 0),
        };
        if rank(a) <= rank(b) { (a, b) } else { (b, a) }
    }
}

/// What a planner is asked: endpoints in degrees, and what it must avoid when replanning.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Start configuration (degrees).
    pub start: Joints,
    /// Goal configuration (degrees).
    pub goal: Joints,
    /// Latent grid nodes and edges to avoid (empty on the first try).
    pub removed: Removed,
}

impl Request {
    /// A first request, nothing removed.
    pub fn new(start: Joints, goal: Joints) -> Self {
        Request {
            start,
            goal,
            removed: Removed::default(),
        }
    }
}

/// A planner's path before validation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Candidate {
    /// The joint path from the requested start to the requested goal (degrees).
    pub joint_path: Vec<Joints>,
    /// The latent path, one latent per joint vertex (latent planners only).
    pub latent_path: Option<Vec<DVec2>>,
    /// The grid node of each joint vertex (latent grid planners only), for repair.
    pub nodes: Option<Vec<NodeId>>,
    /// Residuals of the start and goal inversions in degrees (latent planners only).
    pub inversion_residual_deg: Option<[f64; 2]>,
}

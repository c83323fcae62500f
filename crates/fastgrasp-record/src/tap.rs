//! A guidance provider that forwards to the run's own provider and keeps a copy of the
//! episode's request (object pose, wrist camera, episode counter), so the recording can rebuild
//! the point cloud and candidates the grasp pipeline saw without changing the episode.

use std::sync::{Arc, Mutex};

use fastgrasp_core::ObjectModel;
use fastgrasp_env::{Guidance, GuidanceProvider, GuidanceRequest};
use nalgebra::Matrix3;

/// An owned copy of a [`GuidanceRequest`] (the object is kept by id).
#[derive(Debug, Clone, PartialEq)]
pub struct CapturedRequest {
    pub env_index: usize,
    pub object_id: String,
    pub object_pos: [f64; 3],
    pub object_rot: Matrix3<f64>,
    pub toward_robot: [f64; 3],
    pub camera_pos: [f64; 3],
    pub camera_xmat: [f64; 9],
    pub episode: u64,
    /// The guidance the inner provider returned.
    pub guidance: Guidance,
}

impl CapturedRequest {
    /// The request again, borrowing `object` (which must be the captured one).
    pub fn request<'a>(&self, object: &'a ObjectModel) -> GuidanceRequest<'a> {
        debug_assert_eq!(object.id, self.object_id);
        GuidanceRequest {
            env_index: self.env_index,
            object,
            object_pos: self.object_pos,
            object_rot: self.object_rot,
            toward_robot: self.toward_robot,
            camera_pos: self.camera_pos,
            camera_xmat: self.camera_xmat,
            episode: self.episode,
        }
    }
}

/// Forwards to `inner`, remembering the last request.
pub struct RequestTap {
    inner: Arc<dyn GuidanceProvider>,
    last: Mutex<Option<CapturedRequest>>,
}

impl RequestTap {
    pub fn new(inner: Arc<dyn GuidanceProvider>) -> Self {
        RequestTap {
            inner,
            last: Mutex::new(None),
        }
    }

    /// The last captured request (taken out).
    pub fn take(&self) -> Option<CapturedRequest> {
        self.last.lock().ok().and_then(|mut l| l.take())
    }
}

impl GuidanceProvider for RequestTap {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn guidance(&self, req: &GuidanceRequest<'_>) -> Guidance {
        self.guidance_with_cloud(req).0
    }

    /// The inner provider's guidance and cloud (forwarded, so that a controller reading the
    /// episode's cloud behaves as in an unrecorded run), the request captured.
    fn guidance_with_cloud(
        &self,
        req: &GuidanceRequest<'_>,
    ) -> (Guidance, Option<fastgrasp_env::guidance::PerceivedCloud>) {
        let (guidance, cloud) = self.inner.guidance_with_cloud(req);
        if let Ok(mut l) = self.last.lock() {
            *l = Some(CapturedRequest {
                env_index: req.env_index,
                object_id: req.object.id.clone(),
                object_pos: req.object_pos,
                object_rot: req.object_rot,
                toward_robot: req.toward_robot,
                camera_pos: req.camera_pos,
                camera_xmat: req.camera_xmat,
                episode: req.episode,
                guidance,
            });
        }
        (guidance, cloud)
    }
}

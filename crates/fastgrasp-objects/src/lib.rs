//! FastGrasp objects: the procedural easy/hard library (paper §V-A), OBJ/STL import with
//! shape-preserving repair and convex decomposition, full point clouds (surface sampling + farthest-point sampling) and
//! partial clouds from the wrist depth camera (MuJoCo ray casts, D435i model).

pub mod assemble;
pub mod cloud_io;
pub mod decompose;
pub mod depth_noise;
pub mod easy;
pub mod error;
pub mod fps;
pub mod full_cloud;
pub mod geometry;
pub mod hard;
pub mod hull;
pub mod import;
pub mod import_manifest;
pub mod library;
pub mod mesh;
pub mod mjcf;
pub mod obj;
pub mod part_cache;
pub mod partial_cloud;
pub mod piece;
pub mod repair;
pub mod scene;
pub mod set_io;
pub mod stl;
pub mod tessellate;
pub mod union;

pub use assemble::{ObjectSpec, assemble, object_mesh};
pub use cloud_io::{read_npy, write_npy, write_png};
pub use decompose::DecompositionConfig;
pub use error::ObjectError;
pub use full_cloud::{
    FullCloudConfig, MAX_CLOUD_POINTS, full_cloud, sample_surface, to_object, to_world,
};
pub use import::{
    FolderImport, ImportConfig, ImportFailure, ImportReport, ScaleMode, cavity_open_fraction,
    difficulty_by_complexity, import_mesh, import_mesh_folder, load_mesh_folder,
};
pub use import_manifest::{ImportManifest, ObjectEntry};
pub use library::{LibraryConfig, default_set, generate};
pub use mesh::{Mesh, MeshIssue};
pub use partial_cloud::{
    CameraPose, CloudError, DepthCamera, PartialCloud, PartialCloudConfig, capture_partial_cloud,
};
pub use repair::{RepairReport, repair_mesh};
pub use scene::{DemoView, TableSceneConfig, capture_demo, table_scene};
pub use set_io::{Manifest, load_set, split_counts, write_set};

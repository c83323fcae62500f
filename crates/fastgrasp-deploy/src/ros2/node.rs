//! A ROS 2 node whose DDS participant uses only the loopback interface: discovery by unicast to
//! the well-known localhost ports (RustDDS `same_host_loopback`), no multicast leaves the host.
//! For a robot on a LAN, the participant's interface list is what to change.

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::dds::rustdds::Topic;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile};

use crate::error::{DeployError, Result};

/// A node named `name` on DDS domain `domain_id`, bound to 127.0.0.1.
pub fn loopback_node(domain_id: u16, name: &str) -> Result<Node> {
    let dp = DomainParticipantBuilder::new(domain_id)
        .with_only_networks([std::net::IpAddr::from([127, 0, 0, 1])])
        .same_host_loopback(true)
        .build()
        .map_err(|e| {
            DeployError::ros2(
                format!("DDS participant on domain {domain_id}"),
                format!("{e:?}"),
            )
        })?;
    let ctx = Context::from_domain_participant(dp)
        .map_err(|e| DeployError::ros2("ROS 2 context", format!("{e:?}")))?;
    ctx.new_node(
        NodeName::new("/fastgrasp", name)
            .map_err(|e| DeployError::ros2(format!("node name `{name}`"), e.to_string()))?,
        NodeOptions::new().enable_rosout(false),
    )
    .map_err(|e| DeployError::ros2(format!("ROS 2 node `{name}`"), format!("{e:?}")))
}

/// Reliable (a full send window fails the publish at once: the 15 Hz loop never blocks),
/// volatile, keep the last 4 samples.
pub fn qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Fail)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 4 })
}

/// The topic `full_name` (e.g. `/arm/joint_command`) of type `package/type_name`.
pub fn topic(node: &mut Node, full_name: &str, package: &str, type_name: &str) -> Result<Topic> {
    let (ns, base) = match full_name.rsplit_once('/') {
        Some(("", b)) => ("/", b),
        Some((ns, b)) => (ns, b),
        None => ("/", full_name),
    };
    let name = Name::new(ns, base).map_err(|e| {
        DeployError::ros2(
            format!("topic name `{full_name}`"),
            format!("{e}; use /namespace/name with letters, digits, _"),
        )
    })?;
    node.create_topic(&name, MessageTypeName::new(package, type_name), &qos())
        .map_err(|e| DeployError::ros2(format!("topic `{full_name}`"), format!("{e:?}")))
}

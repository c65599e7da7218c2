//! JSON schemas (schema encoding `jsonschema`) of the Foxglove message types the logs use,
//! written after Foxglove's published definitions (`foxglove.FrameTransforms`,
//! `foxglove.SceneUpdate`, restricted to the fields we write: Foxglove recognises the types by
//! name and reads the fields it knows), plus the schemas of our own JSON channels.

/// Schema name of the transform tree messages.
pub const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
/// Schema name of the 3D scene messages.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";

const TIME: &str = r#"{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;
const DURATION: &str = r#"{"type":"object","title":"duration","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;
const VECTOR3: &str = r#"{"title":"foxglove.Vector3","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}"#;
const QUATERNION: &str = r#"{"title":"foxglove.Quaternion","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}"#;
const COLOR: &str = r#"{"title":"foxglove.Color","type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}}"#;

fn pose() -> String {
    format!(
        r#"{{"title":"foxglove.Pose","type":"object","properties":{{"position":{VECTOR3},"orientation":{QUATERNION}}}}}"#
    )
}

/// `foxglove.FrameTransforms`: `{ transforms: \[FrameTransform\] }`.
pub fn frame_transforms_schema() -> String {
    format!(
        r#"{{"title":"foxglove.FrameTransforms","description":"An array of FrameTransform messages","type":"object","properties":{{"transforms":{{"type":"array","items":{{"title":"foxglove.FrameTransform","type":"object","properties":{{"timestamp":{TIME},"parent_frame_id":{{"type":"string"}},"child_frame_id":{{"type":"string"}},"translation":{VECTOR3},"rotation":{QUATERNION}}}}}}}}}}}"#
    )
}

/// `foxglove.SceneUpdate` with arrow, cube, sphere and line primitives.
pub fn scene_update_schema() -> String {
    let pose = pose();
    let arrow = format!(
        r#"{{"title":"foxglove.ArrowPrimitive","type":"object","properties":{{"pose":{pose},"shaft_length":{{"type":"number"}},"shaft_diameter":{{"type":"number"}},"head_length":{{"type":"number"}},"head_diameter":{{"type":"number"}},"color":{COLOR}}}}}"#
    );
    let sized = |title: &str| {
        format!(
            r#"{{"title":"{title}","type":"object","properties":{{"pose":{pose},"size":{VECTOR3},"color":{COLOR}}}}}"#
        )
    };
    let cube = sized("foxglove.CubePrimitive");
    let sphere = sized("foxglove.SpherePrimitive");
    let point = VECTOR3.replace("foxglove.Vector3", "foxglove.Point3");
    let line = format!(
        r#"{{"title":"foxglove.LinePrimitive","type":"object","properties":{{"type":{{"oneOf":[{{"title":"LINE_STRIP","const":0}},{{"title":"LINE_LOOP","const":1}},{{"title":"LINE_LIST","const":2}}]}},"pose":{pose},"thickness":{{"type":"number"}},"scale_invariant":{{"type":"boolean"}},"points":{{"type":"array","items":{point}}},"color":{COLOR},"colors":{{"type":"array","items":{COLOR}}},"indices":{{"type":"array","items":{{"type":"integer"}}}}}}}}"#
    );
    let deletion = format!(
        r#"{{"title":"foxglove.SceneEntityDeletion","type":"object","properties":{{"timestamp":{TIME},"type":{{"oneOf":[{{"title":"MATCHING_ID","const":0}},{{"title":"ALL","const":1}}]}},"id":{{"type":"string"}}}}}}"#
    );
    let entity = format!(
        r#"{{"title":"foxglove.SceneEntity","type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"id":{{"type":"string"}},"lifetime":{DURATION},"frame_locked":{{"type":"boolean"}},"arrows":{{"type":"array","items":{arrow}}},"cubes":{{"type":"array","items":{cube}}},"spheres":{{"type":"array","items":{sphere}}},"lines":{{"type":"array","items":{line}}}}}}}"#
    );
    format!(
        r#"{{"title":"foxglove.SceneUpdate","description":"An update to the entities displayed in a 3D scene","type":"object","properties":{{"deletions":{{"type":"array","items":{deletion}}},"entities":{{"type":"array","items":{entity}}}}}}}"#
    )
}

/// A schema for one of our JSON channels: an object with the given numeric-array or free fields.
pub fn object_schema(title: &str, description: &str, fields: &[&str]) -> String {
    let props: Vec<String> = fields.iter().map(|f| format!(r#""{f}":{{}}"#)).collect();
    format!(
        r#"{{"title":"{title}","description":"{description}","type":"object","properties":{{"time":{{"type":"number"}},{}}}}}"#,
        props.join(",")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_are_valid_json_with_the_foxglove_titles() {
        for (s, title) in [
            (frame_transforms_schema(), FRAME_TRANSFORMS),
            (scene_update_schema(), SCENE_UPDATE),
            (
                object_schema("aerolink.Command", "c", &["lambda", "phi"]),
                "aerolink.Command",
            ),
        ] {
            let v: serde_json::Value = serde_json::from_str(&s).unwrap();
            assert_eq!(v["title"], title);
            assert_eq!(v["type"], "object");
        }
    }
}

//! DJI WPML missions (`.kmz`), one per sortie (one per UAV without an
//! endurance), as DJI's published WPML reference describes them: a zip
//! archive holding `wpmz/template.kml` (the mission as DJI Pilot 2 edits
//! it) and `wpmz/waylines.wpml` (the mission as the aircraft executes it).
//!
//! - `wpml:missionConfig`: fly to the wayline safely, go home when done
//!   (the last part of a cut sortie; the others hover at their last
//!   waypoint), go back on a lost link, the drone's and payload's
//!   enumeration values from the camera preset.
//! - One `Placemark` per cell, bend around a no-fly zone and climb point,
//!   in flying order (the base is the take-off point, not a placemark):
//!   its WGS84 position, its height, the cruise speed, the photos' heading
//!   and a stop at each point.
//! - At each cell, on reaching it: rotate the gimbal to the setting's pitch,
//!   hover for the hover time, take a photo.
//!
//! **Heights.** The template gives them in the export's altitude frame:
//! `relativeToStartPoint` (relative), `EGM96` (above mean sea level) or
//! `aboveGroundLevel` (above the terrain); the waylines always relative
//! to the take-off point (the base), which over terrain carries the
//! planned terrain following. `wpml:ellipsoidHeight` repeats the height
//! (hexfleet has no geoid model): DJI Pilot 2 recomputes it from the
//! height and the height mode. Speeds above WPML's 15 m/s are refused.

use super::xml::Xml;
use super::{AltitudeFrame, ExportError, ExportFile, Flight, Format, Part, Shot, Waypoints};
use crate::camera::DjiModel;

/// The WPML namespace.
const WPML_NS: &str = "http://www.dji.com/wpmz/1.0.2";
/// The KML namespace.
const KML_NS: &str = "http://www.opengis.net/kml/2.2";
/// WPML's fastest speed, m/s.
const MAX_SPEED_MPS: f64 = 15.0;
/// Stop at each point (so that the photo is taken still).
const TURN_MODE: &str = "toPointAndStopWithDiscontinuityCurvature";

/// One `.kmz` per sortie (or part of one).
pub fn files(w: &Waypoints<'_>) -> Result<Vec<ExportFile>, ExportError> {
    let dji = w.plan.scenario.camera.as_ref().and_then(|s| s.camera.dji.clone());
    let (Some(model), Some(shot)) = (dji, w.shot) else {
        let known: Vec<String> =
            crate::camera::presets().into_iter().filter(|c| c.dji.is_some()).map(|c| c.name).collect();
        return Err(ExportError::NoDjiCamera { known: known.join(", ") });
    };
    let cap = Format::Dji.cap(w.mission.firmware).unwrap_or(usize::MAX);
    if let Some(f) = w.flights.iter().find(|f| f.speed_mps > MAX_SPEED_MPS) {
        return Err(ExportError::Speed {
            format: "DJI WPML",
            uav: f.uav,
            speed_mps: f.speed_mps,
            max_mps: MAX_SPEED_MPS,
        });
    }
    let fail = |e: std::io::Error| ExportError::Write { format: "DJI WPML", reason: e.to_string() };
    let mut files = Vec::new();
    for f in &w.flights {
        for part in w.parts(f, cap) {
            let mission = Mission { w, f, part: &part, model: model.clone(), shot };
            let template = mission.document(true).map_err(fail)?;
            let waylines = mission.document(false).map_err(fail)?;
            let contents = archive(&template, &waylines)
                .map_err(|e| ExportError::Write { format: "DJI WPML", reason: e.to_string() })?;
            files.push(ExportFile { name: w.part_name(f, &part, "kmz"), contents });
        }
    }
    Ok(files)
}

/// The `.kmz`: both files deflated, dated 1980-01-01 (the same plan gives the same bytes).
fn archive(template: &[u8], waylines: &[u8]) -> zip::result::ZipResult<Vec<u8>> {
    super::archive::zip_entries([("wpmz/template.kml", template), ("wpmz/waylines.wpml", waylines)])
}

/// One part of one flight as a DJI mission.
struct Mission<'a> {
    w: &'a Waypoints<'a>,
    f: &'a Flight,
    part: &'a Part<'a>,
    model: DjiModel,
    shot: Shot,
}

impl Mission<'_> {
    /// `template.kml` (`template`) or `waylines.wpml`.
    fn document(&self, template: bool) -> std::io::Result<Vec<u8>> {
        let mut x = Xml::new()?;
        x.open("kml", &[("xmlns", KML_NS), ("xmlns:wpml", WPML_NS)])?;
        x.open("Document", &[])?;
        self.config(&mut x)?;
        x.open("Folder", &[])?;
        let speed = self.f.speed_mps;
        if template {
            x.leaf("wpml:templateType", "waypoint")?;
            x.leaf("wpml:templateId", 0)?;
            x.open("wpml:waylineCoordinateSysParam", &[])?;
            x.leaf("wpml:coordinateMode", "WGS84")?;
            x.leaf("wpml:heightMode", self.height_mode())?;
            x.close("wpml:waylineCoordinateSysParam")?;
            x.leaf("wpml:autoFlightSpeed", speed)?;
            x.leaf("wpml:globalHeight", format!("{:.2}", self.w.mission.altitude_m))?;
            x.leaf("wpml:caliFlightEnable", 0)?;
            x.leaf("wpml:gimbalPitchMode", "usePointSetting")?;
            x.open("wpml:globalWaypointHeadingParam", &[])?;
            x.leaf("wpml:waypointHeadingMode", "smoothTransition")?;
            x.leaf("wpml:waypointHeadingAngle", self.shot.yaw_deg)?;
            x.close("wpml:globalWaypointHeadingParam")?;
            x.leaf("wpml:globalWaypointTurnMode", TURN_MODE)?;
            x.leaf("wpml:globalUseStraightLine", 1)?;
        } else {
            x.leaf("wpml:templateId", 0)?;
            x.leaf("wpml:executeHeightMode", "relativeToStartPoint")?;
            x.leaf("wpml:waylineId", 0)?;
            let (distance, duration) = self.extent();
            x.leaf("wpml:distance", format!("{distance:.1}"))?;
            x.leaf("wpml:duration", format!("{duration:.1}"))?;
            x.leaf("wpml:autoFlightSpeed", speed)?;
        }
        let mut group = 0;
        for (index, wp) in self.part.waypoints.iter().enumerate() {
            x.open("Placemark", &[])?;
            x.open("Point", &[])?;
            x.leaf("coordinates", format!("{:.7},{:.7}", wp.geo.lon_deg, wp.geo.lat_deg))?;
            x.close("Point")?;
            x.leaf("wpml:index", index)?;
            if template {
                let height = self.template_height(wp);
                x.leaf("wpml:ellipsoidHeight", format!("{height:.2}"))?;
                x.leaf("wpml:height", format!("{height:.2}"))?;
                x.leaf("wpml:useGlobalHeight", 0)?;
                x.leaf("wpml:useGlobalSpeed", 1)?;
                x.leaf("wpml:useGlobalHeadingParam", 1)?;
                x.leaf("wpml:useGlobalTurnParam", 1)?;
                x.leaf("wpml:gimbalPitchAngle", self.shot.pitch_deg)?;
            } else {
                x.leaf("wpml:executeHeight", format!("{:.2}", self.w.relative_m(self.f, wp)))?;
                x.leaf("wpml:waypointSpeed", speed)?;
                x.open("wpml:waypointHeadingParam", &[])?;
                x.leaf("wpml:waypointHeadingMode", "smoothTransition")?;
                x.leaf("wpml:waypointHeadingAngle", self.shot.yaw_deg)?;
                x.leaf("wpml:waypointHeadingPathMode", "followBadArc")?;
                x.close("wpml:waypointHeadingParam")?;
                x.open("wpml:waypointTurnParam", &[])?;
                x.leaf("wpml:waypointTurnMode", TURN_MODE)?;
                x.leaf("wpml:waypointTurnDampingDist", 0)?;
                x.close("wpml:waypointTurnParam")?;
            }
            if wp.photo {
                self.actions(&mut x, group, index)?;
                group += 1;
            }
            x.close("Placemark")?;
        }
        x.close("Folder")?;
        x.close("Document")?;
        x.close("kml")?;
        Ok(x.finish())
    }

    /// `wpml:missionConfig`.
    fn config(&self, x: &mut Xml) -> std::io::Result<()> {
        x.open("wpml:missionConfig", &[])?;
        x.leaf("wpml:flyToWaylineMode", "safely")?;
        x.leaf("wpml:finishAction", if self.part.last() { "goHome" } else { "noAction" })?;
        x.leaf("wpml:exitOnRCLost", "executeLostAction")?;
        x.leaf("wpml:executeRCLostAction", "goBack")?;
        x.leaf("wpml:takeOffSecurityHeight", format!("{:.2}", self.w.mission.altitude_m.clamp(1.2, 20.0)))?;
        x.leaf("wpml:globalTransitionalSpeed", self.f.speed_mps)?;
        x.open("wpml:droneInfo", &[])?;
        x.leaf("wpml:droneEnumValue", self.model.drone)?;
        x.leaf("wpml:droneSubEnumValue", self.model.drone_sub)?;
        x.close("wpml:droneInfo")?;
        x.open("wpml:payloadInfo", &[])?;
        x.leaf("wpml:payloadEnumValue", self.model.payload)?;
        x.leaf("wpml:payloadSubEnumValue", self.model.payload_sub)?;
        x.leaf("wpml:payloadPositionIndex", 0)?;
        x.close("wpml:payloadInfo")?;
        x.close("wpml:missionConfig")
    }

    /// The photo actions at a cell: gimbal, hover, photo.
    fn actions(&self, x: &mut Xml, group: usize, index: usize) -> std::io::Result<()> {
        x.open("wpml:actionGroup", &[])?;
        x.leaf("wpml:actionGroupId", group)?;
        x.leaf("wpml:actionGroupStartIndex", index)?;
        x.leaf("wpml:actionGroupEndIndex", index)?;
        x.leaf("wpml:actionGroupMode", "sequence")?;
        x.open("wpml:actionTrigger", &[])?;
        x.leaf("wpml:actionTriggerType", "reachPoint")?;
        x.close("wpml:actionTrigger")?;
        x.open("wpml:action", &[])?;
        x.leaf("wpml:actionId", 0)?;
        x.leaf("wpml:actionActuatorFunc", "gimbalRotate")?;
        x.open("wpml:actionActuatorFuncParam", &[])?;
        x.leaf("wpml:gimbalHeadingYawBase", "aircraft")?;
        x.leaf("wpml:gimbalRotateMode", "absoluteAngle")?;
        x.leaf("wpml:gimbalPitchRotateEnable", 1)?;
        x.leaf("wpml:gimbalPitchRotateAngle", self.shot.pitch_deg)?;
        for axis in ["Roll", "Yaw"] {
            x.leaf(&format!("wpml:gimbal{axis}RotateEnable"), 0)?;
            x.leaf(&format!("wpml:gimbal{axis}RotateAngle"), 0)?;
        }
        x.leaf("wpml:gimbalRotateTimeEnable", 0)?;
        x.leaf("wpml:gimbalRotateTime", 0)?;
        x.leaf("wpml:payloadPositionIndex", 0)?;
        x.close("wpml:actionActuatorFuncParam")?;
        x.close("wpml:action")?;
        x.open("wpml:action", &[])?;
        x.leaf("wpml:actionId", 1)?;
        x.leaf("wpml:actionActuatorFunc", "hover")?;
        x.open("wpml:actionActuatorFuncParam", &[])?;
        x.leaf("wpml:hoverTime", self.f.hover_s)?;
        x.close("wpml:actionActuatorFuncParam")?;
        x.close("wpml:action")?;
        x.open("wpml:action", &[])?;
        x.leaf("wpml:actionId", 2)?;
        x.leaf("wpml:actionActuatorFunc", "takePhoto")?;
        x.open("wpml:actionActuatorFuncParam", &[])?;
        x.leaf("wpml:payloadPositionIndex", 0)?;
        match &self.model.lens {
            Some(lens) => {
                x.leaf("wpml:payloadLensIndex", lens)?;
                x.leaf("wpml:useGlobalPayloadLensIndex", 0)?;
            }
            None => x.leaf("wpml:useGlobalPayloadLensIndex", 1)?,
        }
        x.close("wpml:actionActuatorFuncParam")?;
        x.close("wpml:action")?;
        x.close("wpml:actionGroup")
    }

    /// The template's height mode for the export's altitude frame.
    fn height_mode(&self) -> &'static str {
        match self.w.frame_alt {
            AltitudeFrame::Relative => "relativeToStartPoint",
            AltitudeFrame::Amsl => "EGM96",
            AltitudeFrame::Terrain => "aboveGroundLevel",
        }
    }

    /// A point's height in the template's height mode.
    fn template_height(&self, wp: &super::Waypoint) -> f64 {
        match self.w.frame_alt {
            AltitudeFrame::Relative => self.w.relative_m(self.f, wp),
            AltitudeFrame::Amsl => self.w.altitude_m(self.f, wp),
            AltitudeFrame::Terrain => self.w.agl_m(wp),
        }
    }

    /// The part's flown length (from the take-off point for the first
    /// part, back to it for the last) and duration, metres and seconds.
    fn extent(&self) -> (f64, f64) {
        let all = &self.f.waypoints;
        if self.part.waypoints.is_empty() || all.is_empty() {
            return (0.0, 0.0);
        }
        let start = self.part.start;
        // From the take-off, or from the previous part's last point.
        let from = if self.part.first() { 0 } else { start - 1 };
        let to = if self.part.last() { all.len() - 1 } else { start + self.part.waypoints.len() - 1 };
        let distance = all[from..=to].windows(2).map(|p| p[0].local_m.distance(p[1].local_m)).sum();
        (distance, all[to].eta_s - all[from].eta_s)
    }
}

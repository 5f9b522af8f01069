use super::*;

/// The convex hull of points in the xy plane, counter-clockwise, as
/// indices (Andrew's monotone chain).
fn hull(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    let cross = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (points[o], points[a], points[b]);
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<usize> = Vec::new();
    for &i in &order {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], i) <= 0.0 {
            lower.pop();
        }
        lower.push(i);
    }
    let mut upper: Vec<usize> = Vec::new();
    for &i in order.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], i) <= 0.0 {
            upper.pop();
        }
        upper.push(i);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

pub(super) fn cog(layout: &Layout) -> Finding {
    let points: Vec<(f64, f64)> =
        layout.rotors.iter().map(|r| (r.action.p_OJ_B.x, r.action.p_OJ_B.y)).collect();
    let ring = hull(&points);
    let (cx, cy) = (layout.p_OC_B.x, layout.p_OC_B.y);
    let where_ = format!("({}, {}) m", short(cx), short(cy));
    if ring.len() < 3 {
        let problems = vec![format!(
            "the rotors enclose no area (they lie on one line), so the CoG at {where_} cannot be inside them"
        )];
        return Finding {
            check: Check::Cog,
            holds: false,
            counts: true,
            summary: "no polygon".into(),
            problems,
        };
    }
    // The signed distance to each edge, positive inside (counter-clockwise).
    let mut nearest = (f64::INFINITY, 0, 0);
    for j in 0..ring.len() {
        let (a, b) = (ring[j], ring[(j + 1) % ring.len()]);
        let (ax, ay) = points[a];
        let (bx, by) = points[b];
        let length = (bx - ax).hypot(by - ay);
        let distance = ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)) / length;
        if distance < nearest.0 {
            nearest = (distance, a, b);
        }
    }
    let (distance, a, b) = nearest;
    let edge = format!("the edge from {} to {}", layout.rotors[a].label, layout.rotors[b].label);
    if distance > 0.0 {
        Finding {
            check: Check::Cog,
            holds: true,
            counts: true,
            summary: format!(
                "at {where_} in xy, inside the rotors' polygon, {} m from its nearest edge ({edge})",
                short(distance)
            ),
            problems: Vec::new(),
        }
    } else {
        Finding {
            check: Check::Cog,
            holds: false,
            counts: true,
            summary: format!("at {where_} in xy, outside the rotors' polygon"),
            problems: vec![format!(
                "the CoG at {where_} lies {} m outside the rotors' polygon, beyond {edge}: hover needs a rotor to pull down, which none can",
                short(-distance)
            )],
        }
    }
}

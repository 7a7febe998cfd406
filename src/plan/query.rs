//! One route query on a loaded map, the way every caller plans (`plan`, `plan --routes`, the
//! batch run's routes, the survey's connections): the grid A* (over cells, or over (cell,
//! heading) with turn costs; with landmarks, their bound), then, any-angle, the route pulled
//! taut.

use super::{LayeredMap, PlanOptions, Route, any_angle, astar, landmarks, turns};

/// What one query planned: the route (taut when planned any-angle), its turning (turn units, turn
/// penalty) when planned with turn costs, and the grid route it came from.
pub(crate) struct Planned {
    pub route: Route,
    pub turning: Option<(f64, f64)>,
    pub grid_route: Route,
}

/// One query on a loaded map: A* (over cells, or over (cell, heading) with turn costs; with
/// `landmarks`, their bound, forward only), then, with `any_angle`, the route pulled taut.
/// `None` when no route exists.
pub(crate) fn plan_cells(
    map: &LayeredMap,
    (start, goal): (usize, usize),
    opts: &PlanOptions,
    (turn_costs, landmarks): (Option<&turns::TurnCosts>, Option<&landmarks::Landmarks>),
    any_angle: bool,
) -> Option<Planned> {
    let (route, turning) = match (turn_costs, landmarks) {
        (None, Some(l)) => (
            landmarks::astar_landmarks(map, (start, goal), opts, l)?,
            None,
        ),
        (None, None) => (astar(map, start, goal, opts)?, None),
        (Some(t), _) => {
            let r = turns::astar_turns(map, start, goal, opts, t)?;
            (r.route, Some((r.turn_units, r.turn_penalty)))
        }
    };
    if !any_angle {
        return Some(Planned {
            grid_route: route.clone(),
            route,
            turning,
        });
    }
    let taut = any_angle::pull_taut(map, &route, opts, turn_costs.zip(turning.map(|t| t.1)));
    let units = any_angle::bearing_changes(map, &taut.route.cells).1;
    Some(Planned {
        turning: taut.turn_penalty.map(|p| (units, p)),
        route: taut.route,
        grid_route: route,
    })
}

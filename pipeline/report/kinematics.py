"""The kinematics section: pose table, range, mobility and Figures 8-9."""

from __future__ import annotations

from linkfinger.cad import kinematics, mobility
from linkfinger.pipeline.output import figure_png
from linkfinger.pipeline.report.kinematics_figures import coordinates_figure, trajectories_figure
from linkfinger.pipeline.report.model import Section, markdown_table, text_table

TABLE_HEADERS = ["CD mm", "DG mm", "PIP deg", "DIP deg", "EF mm", "FI mm", "Kx mm", "Ky mm"]


def kinematics_data(linkage, lengths: list[tuple[float, float]]) -> dict:
    """The JSON document of `linkfinger kinematics --json`."""
    poses = [kinematics.pose(linkage, cd, dg).to_dict() for cd, dg in lengths]
    assemblable = kinematics.assemblable_range(linkage)
    return {
        "poses": poses,
        "range": {
            "CD": list(linkage.range_of("CD")),
            "DG": list(linkage.range_of("DG")),
        },
        "assemblable_range": {k: list(v) for k, v in assemblable.items()},
        "mobility": {
            "simplified": mobility.simplified_finger().mobility(),
            "full": mobility.full_finger().mobility(),
        },
    }


def table_rows(data: dict) -> list[list]:
    return [
        [p["CD"], p["DG"], p["pip_deg"], p["dip_deg"], p["EF"], p["FI"], *p["points"]["K"]]
        for p in data["poses"]
    ]


def terminal_table(data: dict) -> str:
    rng = data["range"]
    mob = data["mobility"]["simplified"]
    return "\n".join(
        [
            text_table(TABLE_HEADERS, table_rows(data), ".2f"),
            "",
            f"stroke: CD {rng['CD'][0]:g}..{rng['CD'][1]:g} mm, DG {rng['DG'][0]:g}..{rng['DG'][1]:g} mm; "
            f"mobility F = {mob['F']} (n = {mob['n']}, j = {mob['j']}, sum f = {mob['sum_f']})",
        ]
    )


def figures(linkage) -> dict[str, bytes]:
    return {
        "kinematics_coordinates.png": figure_png(coordinates_figure(linkage)),
        "kinematics_trajectories.png": figure_png(trajectories_figure(linkage)),
    }


def kinematics_section(config, n_poses: int = 8) -> Section:
    linkage = config.design.linkage
    data = kinematics_data(linkage, kinematics.coupled_path(linkage, n_poses))
    simplified, full = data["mobility"]["simplified"], data["mobility"]["full"]
    assem = data["assemblable_range"]
    md = "\n".join(
        [
            "Both strings pulled together from full extension to full flexion "
            "(PIP = 180° - θ1, DIP = 180° - θ2, eq. 16 and 26; points by the D-H product, eq. 31-51).",
            "",
            markdown_table(TABLE_HEADERS, table_rows(data), ".2f"),
            "",
            f"- Stroke: CD {data['range']['CD'][0]:g}-{data['range']['CD'][1]:g} mm, "
            f"DG {data['range']['DG'][0]:g}-{data['range']['DG'][1]:g} mm; "
            f"the loops close for CD in [{assem['CD'][0]:.2f}, {assem['CD'][1]:.2f}] mm and "
            f"DG in [{assem['DG'][0]:.2f}, {assem['DG'][1]:.2f}] mm.",
            f"- Mobility (eq. 1): {simplified['mechanism']}: F = 3({simplified['n']} - {simplified['j']} - 1) + "
            f"{simplified['sum_f']} = **{simplified['F']}**; {full['mechanism']}, counting multiple joints: "
            f"F = 3({full['n']} - {full['j']} - 1) + {full['sum_f']} = {full['F']}.",
            "",
            "![Coordinates of D, G, K](figures/kinematics_coordinates.png)",
            "",
            "![Trajectories and configuration space](figures/kinematics_trajectories.png)",
        ]
    )
    return Section("kinematics", "Kinematics", md, data, figures(linkage))

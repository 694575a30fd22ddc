//! SVG assembly sheets, previews and tube meshes. Reads plans and networks; nothing imports it.

"""Many records: campaigns against a scene, fragility analyses, their files and the OpenQuake
export."""

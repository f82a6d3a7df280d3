# cell: see ../shared/DESIGN.md; targets are added by the issue that builds this folder.

# The operator API (cell/api) and its client cellctl (cell/cellctl): see cell/api/openapi.yaml.
add_subdirectory(api)

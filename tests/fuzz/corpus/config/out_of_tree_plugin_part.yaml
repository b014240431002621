# A part that loads the plugin. The plugin path is relative, so it is taken against this
# file's directory: build/ next to this file, where the README's cmake command builds it.
part: sdk
plugins: [build/libexample_plugin.so]
loops: {main: {period: 10ms}}
groups:
  g:
    modules:
      src:   {type: control.Waypoints, params: {targets: "3"}}   # built into `mca`: a constant 3
      scale: {type: example.Scale, params: {factor: 1.5}}        # from the plugin
    edges:
      - src.co.target -> scale.si.x

# Blender/Cycles stand-in for illum lookdev's first look (issue #10), run by
# bench/lookdev_peer_bench.sh, never by ctest or CI:
#   blender -b --factory-startup --python bench/peers/blender_lookdev.py -- SPP OUT.png
# A smooth sphere on a shadow-catcher ground under a uniform white world (Blender's material
# preview uses its own studio HDRIs, which Debian's package does not ship), the material of
# lookdev_bench.sh (Kd 0.7 0.1 0.1, Ks 0.3, Ns 200 -> Principled roughness 0.1), 512x512, SPP
# samples, CPU with 2 threads, no denoiser. Prints {"render_s": seconds} for the render call.
import json
import sys
import time

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
spp, out = int(argv[0]), argv[1]

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = spp
scene.cycles.use_adaptive_sampling = False
scene.cycles.use_denoising = False
scene.render.threads_mode = "FIXED"
scene.render.threads = 2
scene.render.resolution_x = scene.render.resolution_y = 512
scene.render.resolution_percentage = 100
scene.render.film_transparent = False
scene.render.filepath = out

world = bpy.data.worlds.new("white")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (1, 1, 1, 1)
scene.world = world

bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1, location=(0, 0, 1))
bpy.ops.object.shade_smooth()
ball = bpy.context.active_object
mat = bpy.data.materials.new("red")
mat.use_nodes = True
bsdf = mat.node_tree.nodes["Principled BSDF"]
bsdf.inputs["Base Color"].default_value = (0.7, 0.1, 0.1, 1)
bsdf.inputs["Roughness"].default_value = 0.1
bsdf.inputs["Specular"].default_value = 0.3
ball.data.materials.append(mat)

bpy.ops.mesh.primitive_plane_add(size=20, location=(0, 0, 0))
bpy.context.active_object.is_shadow_catcher = True

cam_data = bpy.data.cameras.new("cam")
cam_data.angle = 0.6
cam = bpy.data.objects.new("cam", cam_data)
cam.location = (0, -5.5, 2.2)
cam.rotation_euler = (1.35, 0, 0)
scene.collection.objects.link(cam)
scene.camera = cam

t = time.time()
bpy.ops.render.render(write_still=True)
print(json.dumps({"render_s": time.time() - t}))

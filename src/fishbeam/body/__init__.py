"""The fish: kinematics, morphology, the head frame and its fictitious forces, tracker import.

``kinematics``   opening kinematics.nc; the centreline and head frame between samples
``morphology``   cross-section area, second moment, density
``frames``       head frame, its motion, fictitious forces S13-S15
``derivatives``  time derivatives of sampled kinematics
``trackers``     tracker keypoints (DeepLabCut, SLEAP, CSV, NumPy) to kinematics.nc
``eel3d``        kinematics and morphology of IBAMR's eel3d example from its definitions
``signals``      small signal helpers (dominant period)

Nothing is imported here.
"""

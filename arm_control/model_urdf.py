"""The two-link arm of `model.ArmModel` as URDF text, for ROS tools and rigid-body libraries."""


def urdf_text(model, joints=('joint1', 'joint2'), name='arm_control_2dof'):
    """
    Write a single two-link arm as URDF text.

    The model's plane (x, y) with gravity along -y is the URDF's x-z plane with gravity along
    -z; both joints turn about -y, so a positive angle raises the link as in the model. Link
    lengths, masses, inertias (kg m^2), damping (N m s/rad), Coulomb friction and the torque
    limit (N m) are written with every digit (repr), so the URDF's model is the same arm.

    Parameters
    ----------
    model : model.ArmModel
        A single arm (not a batch).
    joints : tuple of str, optional
        The names of the two joints.
    name : str, optional
        The robot's name.

    Returns
    -------
    str
        The URDF document.

    """
    links, joint_tags = ['  <link name="base_link"/>'], []
    parent, origin = 'base_link', 0.0
    for i in range(2):
        m, lc, inertia = float(model.m[i]), float(model.lc[i]), float(model.I[i])
        links.append(
            f'  <link name="link{i + 1}">\n'
            f'    <inertial>\n'
            f'      <origin xyz="{lc!r} 0 0" rpy="0 0 0"/>\n'
            f'      <mass value="{m!r}"/>\n'
            f'      <inertia ixx="{inertia!r}" ixy="0" ixz="0" iyy="{inertia!r}" iyz="0"'
            f' izz="{inertia!r}"/>\n'
            f'    </inertial>\n'
            f'  </link>')
        joint_tags.append(
            f'  <joint name="{joints[i]}" type="continuous">\n'
            f'    <parent link="{parent}"/>\n'
            f'    <child link="link{i + 1}"/>\n'
            f'    <origin xyz="{origin!r} 0 0" rpy="0 0 0"/>\n'
            f'    <axis xyz="0 -1 0"/>\n'
            f'    <limit effort="{float(model.tau_max)!r}" velocity="100.0"/>\n'
            f'    <dynamics damping="{float(model.b[i])!r}"'
            f' friction="{float(model.fc[i])!r}"/>\n'
            f'  </joint>')
        parent, origin = f'link{i + 1}', float(model.L[i])
    body = '\n'.join(links + joint_tags)
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n{body}\n</robot>\n'

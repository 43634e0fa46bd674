/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2011-2017 OpenFOAM Foundation
    Modified for the bridge project (locally averaged CFD-DEM equations,
    FIFO coupling): derived from interFoam of OpenFOAM v1912.
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Description
    Phase-fraction equation with the void fraction eps (derived from the
    VoF/alphaEqn.H of interFoam, Euler time scheme only, no sub-cycling):

        ddt(eps*alpha) + div(phiEps*alpha) + div(epsf*phir*alpha*(1-alpha))
      = alpha*(ddt(eps) + div(phiEps))     [optional continuity correction]

    solved with MULES bounded between 0 and 1 as in interFoam (implicit
    upwind predictor + limited high-order correction when MULESCorr is on,
    explicit MULES otherwise).

\*---------------------------------------------------------------------------*/

{
    word alphaScheme("div(phi,alpha)");
    word alpharScheme("div(phirb,alpha)");

    const bool epsCorr =
        pimple.dict().lookupOrDefault<Switch>
        (
            "voidfractionContinuityCorrection",
            true
        );

    if (epsCorr)
    {
        alphaSp =
            (fvc::ddt(voidfraction) + fvc::div(phiEps))().internalField();
    }
    else
    {
        alphaSp = dimensionedScalar(alphaSp.dimensions(), Zero);
    }

    // Standard face-flux compression coefficient (interstitial velocity)
    surfaceScalarField phic(mixture.cAlpha()*mag(phi/mesh.magSf()));

    // Optional isotropic compression contribution
    if (icAlpha > 0)
    {
        phic *= (1.0 - icAlpha);
        phic += (mixture.cAlpha()*icAlpha)*fvc::interpolate(mag(U));
    }

    // Optional shear compression contribution
    if (scAlpha > 0)
    {
        phic +=
            scAlpha*mag(mesh.delta() & fvc::interpolate(symm(fvc::grad(U))));
    }

    // No interface compression at non-coupled boundary faces
    surfaceScalarField::Boundary& phicBf = phic.boundaryFieldRef();
    forAll(phic.boundaryField(), patchi)
    {
        fvsPatchScalarField& phicp = phicBf[patchi];
        if (!phicp.coupled())
        {
            phicp == 0;
        }
    }

    if (MULESCorr)
    {
        fvScalarMatrix alpha1Eqn
        (
            fv::EulerDdtScheme<scalar>(mesh).fvmDdt(voidfraction, alpha1)
          + fv::gaussConvectionScheme<scalar>
            (
                mesh,
                phiEps,
                upwind<scalar>(mesh, phiEps)
            ).fvmDiv(phiEps, alpha1)
        );

        if (epsCorr)
        {
            alpha1Eqn -= fvm::Sp(alphaSp, alpha1);
        }

        alpha1Eqn.solve();

        Info<< "Phase-1 volume fraction = "
            << alpha1.weightedAverage(mesh.Vsc()).value()
            << "  Min(" << alpha1.name() << ") = " << min(alpha1).value()
            << "  Max(" << alpha1.name() << ") = " << max(alpha1).value()
            << endl;

        tmp<surfaceScalarField> talphaPhi1UD(alpha1Eqn.flux());
        alphaPhi10 = talphaPhi1UD();

        if (alphaApplyPrevCorr && talphaPhi1Corr0.valid())
        {
            Info<< "Applying the previous iteration compression flux" << endl;
            if (epsCorr)
            {
                MULES::correct
                (
                    voidfraction,
                    alpha1,
                    alphaPhi10,
                    talphaPhi1Corr0.ref(),
                    alphaSp,
                    (-alphaSp*alpha1())(),
                    oneField(),
                    zeroField()
                );
            }
            else
            {
                MULES::correct
                (
                    voidfraction,
                    alpha1,
                    alphaPhi10,
                    talphaPhi1Corr0.ref(),
                    oneField(),
                    zeroField()
                );
            }

            alphaPhi10 += talphaPhi1Corr0();
        }

        // Cache the upwind flux
        talphaPhi1Corr0 = talphaPhi1UD;

        alpha2 = 1.0 - alpha1;

        mixture.correct();
    }

    for (int aCorr=0; aCorr<nAlphaCorr; aCorr++)
    {
        surfaceScalarField phir(phic*mixture.nHatf());

        tmp<surfaceScalarField> talphaPhi1Un
        (
            fvc::flux(phiEps, alpha1, alphaScheme)
          + epsf
           *fvc::flux
            (
               -fvc::flux(-phir, alpha2, alpharScheme),
                alpha1,
                alpharScheme
            )
        );

        if (MULESCorr)
        {
            tmp<surfaceScalarField> talphaPhi1Corr
            (
                talphaPhi1Un() - alphaPhi10
            );
            volScalarField alpha10("alpha10", alpha1);

            if (epsCorr)
            {
                MULES::correct
                (
                    voidfraction,
                    alpha1,
                    talphaPhi1Un(),
                    talphaPhi1Corr.ref(),
                    alphaSp,
                    (-alphaSp*alpha1())(),
                    oneField(),
                    zeroField()
                );
            }
            else
            {
                MULES::correct
                (
                    voidfraction,
                    alpha1,
                    talphaPhi1Un(),
                    talphaPhi1Corr.ref(),
                    oneField(),
                    zeroField()
                );
            }

            // Under-relax the correction for all but the 1st corrector
            if (aCorr == 0)
            {
                alphaPhi10 += talphaPhi1Corr();
            }
            else
            {
                alpha1 = 0.5*alpha1 + 0.5*alpha10;
                alphaPhi10 += 0.5*talphaPhi1Corr();
            }
        }
        else
        {
            alphaPhi10 = talphaPhi1Un;

            if (epsCorr)
            {
                MULES::explicitSolve
                (
                    voidfraction,
                    alpha1,
                    phiEps,
                    alphaPhi10,
                    zeroField(),
                    (alphaSp*min(alpha1(), scalar(1)))(),
                    oneField(),
                    zeroField()
                );
            }
            else
            {
                MULES::explicitSolve
                (
                    voidfraction,
                    alpha1,
                    phiEps,
                    alphaPhi10,
                    zeroField(),
                    zeroField(),
                    oneField(),
                    zeroField()
                );
            }
        }

        alpha2 = 1.0 - alpha1;

        mixture.correct();
    }

    if (alphaApplyPrevCorr && MULESCorr)
    {
        talphaPhi1Corr0 = alphaPhi10 - talphaPhi1Corr0;
        talphaPhi1Corr0.ref().rename("alphaPhi1Corr0");
    }
    else
    {
        talphaPhi1Corr0.clear();
    }

    // Mass flux for the momentum equation (Euler)
    rhoPhi = alphaPhi10*(rho1 - rho2) + phiEps*rho2;

    Info<< "Water volume (sum eps*alpha*V) = "
        << gSum(voidfraction.primitiveField()*alpha1.primitiveField()*mesh.V())
        << "  Min(" << alpha1.name() << ") = " << min(alpha1).value()
        << "  Max(" << alpha1.name() << ") = " << max(alpha1).value()
        << endl;
}

rho == alpha1*rho1 + alpha2*rho2;
rhoEps == voidfraction*rho;
